//! The JSON style of world files: objects one key per line, arrays of numbers on one line.
//!
//! A `serde_json` formatter, so that a serialised world looks like the files in `worlds/`
//! (`"center": [0.6, 0.2]` rather than one number per line) and the built-in files are
//! reproduced byte for byte by [`WorldFile::to_json`](super::WorldFile::to_json).

use std::io;

use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};

/// Serialises `value` in the world-file style (two-space indent, inline scalar arrays) followed
/// by a newline.
pub fn to_string<T: Serialize>(value: &T) -> Result<String, serde_json::Error> {
    let mut out = Vec::new();
    let mut serializer = serde_json::Serializer::with_formatter(&mut out, InlineArrays::default());
    value.serialize(&mut serializer)?;
    out.push(b'\n');
    // serde_json writes UTF-8 only.
    Ok(String::from_utf8(out).unwrap_or_default())
}

/// An open container.
enum Frame {
    Object { has_value: bool },
    Array { multiline: bool },
}

/// Pretty printer that keeps arrays on one line unless they hold objects or arrays.
#[derive(Default)]
pub struct InlineArrays {
    stack: Vec<Frame>,
    /// An array element is about to be written; `Some(first)`.
    pending: Option<bool>,
}

impl InlineArrays {
    fn indent<W: ?Sized + io::Write>(w: &mut W, depth: usize) -> io::Result<()> {
        for _ in 0..depth {
            w.write_all(b"  ")?;
        }
        Ok(())
    }

    /// Before a scalar: an inline separator if it is an array element.
    fn scalar<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        match self.pending.take() {
            Some(false) => w.write_all(b", "),
            _ => Ok(()),
        }
    }

    /// Before a container: if it is an array element, the array becomes multi-line.
    fn container<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        if let Some(first) = self.pending.take() {
            w.write_all(if first { b"\n" } else { b",\n" })?;
            Self::indent(w, self.stack.len())?;
            if let Some(Frame::Array { multiline }) = self.stack.last_mut() {
                *multiline = true;
            }
        }
        Ok(())
    }
}

macro_rules! scalar_writers {
    ($($name:ident: $t:ty),* $(,)?) => {$(
        fn $name<W: ?Sized + io::Write>(&mut self, w: &mut W, value: $t) -> io::Result<()> {
            self.scalar(w)?;
            CompactFormatter.$name(w, value)
        }
    )*};
}

impl Formatter for InlineArrays {
    scalar_writers!(
        write_bool: bool, write_i8: i8, write_i16: i16, write_i32: i32, write_i64: i64,
        write_i128: i128, write_u8: u8, write_u16: u16, write_u32: u32, write_u64: u64,
        write_u128: u128, write_f32: f32, write_f64: f64, write_number_str: &str,
        write_raw_fragment: &str, write_byte_array: &[u8],
    );

    fn write_null<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.scalar(w)?;
        w.write_all(b"null")
    }

    fn begin_string<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.scalar(w)?;
        w.write_all(b"\"")
    }

    fn begin_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.container(w)?;
        self.stack.push(Frame::Array { multiline: false });
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        if let Some(Frame::Array { multiline: true }) = self.stack.pop() {
            w.write_all(b"\n")?;
            Self::indent(w, self.stack.len())?;
        }
        w.write_all(b"]")
    }

    fn begin_array_value<W: ?Sized + io::Write>(
        &mut self,
        _w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.pending = Some(first);
        Ok(())
    }

    fn end_array_value<W: ?Sized + io::Write>(&mut self, _w: &mut W) -> io::Result<()> {
        Ok(())
    }

    fn begin_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.container(w)?;
        self.stack.push(Frame::Object { has_value: false });
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        if let Some(Frame::Object { has_value: true }) = self.stack.pop() {
            w.write_all(b"\n")?;
            Self::indent(w, self.stack.len())?;
        }
        w.write_all(b"}")
    }

    fn begin_object_key<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        w.write_all(if first { b"\n" } else { b",\n" })?;
        Self::indent(w, self.stack.len())
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + io::Write>(&mut self, _w: &mut W) -> io::Result<()> {
        if let Some(Frame::Object { has_value }) = self.stack.last_mut() {
            *has_value = true;
        }
        Ok(())
    }
}
