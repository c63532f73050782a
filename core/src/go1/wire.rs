//! Little-endian cursors over packed Go1 packets (internal).
//!
//! Both cursors are total: a read past the end yields zeros and a write past
//! the end is dropped, so no input can make them panic. The codecs check the
//! packet length first and assert the cursor offsets against DESIGN.md §5 in
//! their tests, so neither case happens in practice.

/// Reads packed little-endian fields in order.
#[derive(Debug)]
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    offset: usize,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, offset: 0 }
    }

    /// Offset of the next byte to read.
    pub(crate) fn offset(&self) -> usize {
        self.offset
    }

    pub(crate) fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        if let Some(src) = self.bytes.get(self.offset..self.offset + N) {
            out.copy_from_slice(src);
        }
        self.offset += N;
        out
    }

    pub(crate) fn u8(&mut self) -> u8 {
        u8::from_le_bytes(self.bytes())
    }

    pub(crate) fn i8(&mut self) -> i8 {
        i8::from_le_bytes(self.bytes())
    }

    pub(crate) fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.bytes())
    }

    pub(crate) fn i16(&mut self) -> i16 {
        i16::from_le_bytes(self.bytes())
    }

    pub(crate) fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }

    pub(crate) fn i32(&mut self) -> i32 {
        i32::from_le_bytes(self.bytes())
    }

    pub(crate) fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.bytes())
    }

    pub(crate) fn f32s<const N: usize>(&mut self) -> [f32; N] {
        std::array::from_fn(|_| self.f32())
    }

    pub(crate) fn u32s<const N: usize>(&mut self) -> [u32; N] {
        std::array::from_fn(|_| self.u32())
    }
}

/// Writes packed little-endian fields in order.
#[derive(Debug)]
pub(crate) struct Writer<'a> {
    bytes: &'a mut [u8],
    offset: usize,
}

impl<'a> Writer<'a> {
    pub(crate) fn new(bytes: &'a mut [u8]) -> Self {
        Self { bytes, offset: 0 }
    }

    /// Offset of the next byte to write.
    pub(crate) fn offset(&self) -> usize {
        self.offset
    }

    pub(crate) fn bytes(&mut self, src: &[u8]) {
        let end = self.offset + src.len();
        if let Some(dst) = self.bytes.get_mut(self.offset..end) {
            dst.copy_from_slice(src);
        }
        self.offset = end;
    }

    pub(crate) fn u8(&mut self, value: u8) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn i8(&mut self, value: i8) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn u16(&mut self, value: u16) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn i16(&mut self, value: i16) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn u32(&mut self, value: u32) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn i32(&mut self, value: i32) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn f32(&mut self, value: f32) {
        self.bytes(&value.to_le_bytes());
    }

    pub(crate) fn f32s(&mut self, values: &[f32]) {
        for &value in values {
            self.f32(value);
        }
    }

    pub(crate) fn u32s(&mut self, values: &[u32]) {
        for &value in values {
            self.u32(value);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_past_the_end_give_zeros_without_panicking() {
        let mut reader = Reader::new(&[0x01, 0x02]);
        assert_eq!(reader.u16(), 0x0201);
        assert_eq!(reader.u32(), 0);
        assert_eq!(reader.offset(), 6);
    }

    #[test]
    fn writes_past_the_end_are_dropped_without_panicking() {
        let mut buffer = [0u8; 3];
        let mut writer = Writer::new(&mut buffer);
        writer.u16(0xBEEF);
        writer.u32(0xFFFF_FFFF);
        assert_eq!(writer.offset(), 6);
        assert_eq!(buffer, [0xEF, 0xBE, 0x00]);
    }
}
