//! Regression tests (issue 11): resources.

#[allow(unused_imports)]
use crate::support;
