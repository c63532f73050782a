//! Regression tests (issue 11): params.

#[allow(unused_imports)]
use crate::support;
