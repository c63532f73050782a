//! Splits a serial byte stream into lines (LF, CRLF or a lone CR), with a
//! fixed buffer and a maximum line length, so that a line reaches the
//! parser whole or not at all.

/// What [`LineFramer::push`] found in the bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameEvent<'a> {
    /// A complete, non-empty line without its terminator.
    Line(&'a [u8]),
    /// A line longer than the maximum was dropped whole.
    Overlong,
    /// The bytes before the first terminator after a (re)start were dropped:
    /// the port may have opened in the middle of a line.
    PartialDropped,
}

/// Where the framer is in the stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Waiting for the first terminator; bytes so far are a fragment.
    Syncing {
        /// Whether any fragment byte was seen.
        dirty: bool,
    },
    /// Collecting a line into the buffer.
    Collecting,
    /// The current line overflowed; skipping to its end.
    Discarding,
}

/// A line splitter over a buffer allocated once.
#[derive(Debug)]
pub struct LineFramer {
    buf: Box<[u8]>,
    len: usize,
    state: State,
}

impl LineFramer {
    /// A framer that accepts lines of up to `max_line_bytes` bytes (without
    /// the terminator) and starts unsynchronised.
    #[must_use]
    pub fn new(max_line_bytes: usize) -> Self {
        Self {
            buf: vec![0; max_line_bytes.max(1)].into_boxed_slice(),
            len: 0,
            state: State::Syncing { dirty: false },
        }
    }

    /// A framer that trusts the stream to start at a line boundary.
    #[must_use]
    pub fn new_synced(max_line_bytes: usize) -> Self {
        let mut framer = Self::new(max_line_bytes);
        framer.state = State::Collecting;
        framer
    }

    /// Forgets any partial line and waits for the next terminator (after a
    /// read error or a reopen: the stream may resume mid-line).
    pub fn resync(&mut self) {
        self.len = 0;
        self.state = State::Syncing { dirty: false };
    }

    /// Feeds `bytes`, calling `on_event` for every complete line and every
    /// dropped piece. Empty lines (as between the CR and LF of CRLF) are
    /// skipped silently. A line still open at the end stays buffered.
    pub fn push(&mut self, bytes: &[u8], mut on_event: impl FnMut(FrameEvent<'_>)) {
        for &byte in bytes {
            let terminator = byte == b'\n' || byte == b'\r';
            match self.state {
                State::Syncing { dirty } => {
                    if terminator {
                        if dirty {
                            on_event(FrameEvent::PartialDropped);
                        }
                        self.state = State::Collecting;
                    } else {
                        self.state = State::Syncing { dirty: true };
                    }
                }
                State::Discarding => {
                    if terminator {
                        on_event(FrameEvent::Overlong);
                        self.state = State::Collecting;
                    }
                }
                State::Collecting => {
                    if terminator {
                        if self.len > 0 {
                            on_event(FrameEvent::Line(&self.buf[..self.len]));
                        }
                        self.len = 0;
                    } else if self.len == self.buf.len() {
                        self.len = 0;
                        self.state = State::Discarding;
                    } else {
                        self.buf[self.len] = byte;
                        self.len += 1;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(framer: &mut LineFramer, bytes: &[u8]) -> Vec<String> {
        let mut out = Vec::new();
        framer.push(bytes, |e| {
            out.push(match e {
                FrameEvent::Line(l) => String::from_utf8_lossy(l).into_owned(),
                FrameEvent::Overlong => "<overlong>".into(),
                FrameEvent::PartialDropped => "<partial>".into(),
            });
        });
        out
    }

    #[test]
    fn lf_crlf_and_cr_all_end_lines() {
        let mut f = LineFramer::new_synced(64);
        assert_eq!(frame(&mut f, b"a\nb\r\nc\rd"), ["a", "b", "c"]);
        assert_eq!(frame(&mut f, b"e\n"), ["de"]);
    }

    #[test]
    fn a_line_split_across_reads_is_joined() {
        let mut f = LineFramer::new_synced(64);
        assert!(frame(&mut f, b"1,2,").is_empty());
        assert!(frame(&mut f, b"3,4").is_empty());
        assert_eq!(frame(&mut f, b",5\r\n"), ["1,2,3,4,5"]);
    }

    #[test]
    fn the_leading_fragment_is_dropped_until_synced() {
        let mut f = LineFramer::new(64);
        assert_eq!(
            frame(&mut f, b"3,4,5\r\n1,2,3,4,5\r\n"),
            ["<partial>", "1,2,3,4,5"]
        );
        // A clean start (terminator first) drops nothing.
        let mut f = LineFramer::new(64);
        assert_eq!(frame(&mut f, b"\nx\n"), ["x"]);
        f.push(b"half", |_| {});
        f.resync();
        assert_eq!(frame(&mut f, b"lf\nnext\n"), ["<partial>", "next"]);
    }

    #[test]
    fn overlong_lines_are_dropped_whole() {
        let mut f = LineFramer::new_synced(4);
        assert_eq!(
            frame(&mut f, b"1234\n12345\nok\n"),
            ["1234", "<overlong>", "ok"]
        );
        assert_eq!(frame(&mut f, b"123456789"), Vec::<String>::new());
        assert_eq!(frame(&mut f, b"\r\nab\n"), ["<overlong>", "ab"]);
    }
}
