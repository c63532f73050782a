//! Regression tests (issue 11): recordings.

#[allow(unused_imports)]
use crate::support;
