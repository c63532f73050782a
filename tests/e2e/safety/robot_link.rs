//! Regression tests (issue 11): robot_link.

#[allow(unused_imports)]
use crate::support;
