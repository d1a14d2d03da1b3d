//! mphrl
