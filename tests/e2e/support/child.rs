//! Child processes of a test: the stand-ins and the binary's other
//! commands, killed and reaped however the test ends.

use std::io::{BufRead, BufReader};
use std::process::Child;

/// A child killed (and reaped) on drop.
#[derive(Debug)]
pub struct Killed(pub Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The first line the child prints (a stand-in's address or pty),
/// trimmed; the child's stdout must be piped.
pub fn first_line(child: &mut Child) -> String {
    let stdout = child.stdout.take().expect("stdout");
    let mut line = String::new();
    BufReader::new(stdout).read_line(&mut line).expect("line");
    line.trim().to_owned()
}
