//! The message of the last failed call, per thread, in a fixed buffer (no allocation, also on
//! the error path of a control step).

use core::cell::RefCell;
use core::fmt::Write;
use std::ffi::c_char;

use crate::FtcStatus;

/// Bytes kept of a message (longer ones are cut at a character boundary), NUL included.
const CAPACITY: usize = 512;

#[repr(C)] // `bytes` first: `ftc_last_error` points at it.
struct Buffer {
    bytes: [u8; CAPACITY],
    len: usize,
}

impl Write for Buffer {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let room = CAPACITY - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.bytes[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        Ok(())
    }
}

thread_local! {
    static LAST: RefCell<Buffer> = const {
        RefCell::new(Buffer {
            bytes: [0; CAPACITY],
            len: 0,
        })
    };
}

/// Records `message` as the calling thread's last error; returns [`FtcStatus::Panic`] (for
/// [`guard`](crate::guard)'s use; other callers pass their own status on).
pub(crate) fn set_error(message: core::fmt::Arguments<'_>) -> FtcStatus {
    LAST.with(|b| {
        if let Ok(mut b) = b.try_borrow_mut() {
            b.len = 0;
            let _ = b.write_fmt(message);
            let end = b.len;
            b.bytes[end] = 0;
        }
    });
    FtcStatus::Panic
}

/// The message of the last failed call on the calling thread (NUL-terminated UTF-8, at most
/// 511 bytes; empty if none failed). Valid until the next call into this library on the same
/// thread; never null.
#[unsafe(no_mangle)]
pub extern "C" fn ftc_last_error() -> *const c_char {
    LAST.with(|b| b.as_ptr().cast_const().cast::<u8>().cast::<c_char>())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last() -> String {
        // SAFETY: the buffer is NUL-terminated and lives as long as the thread.
        unsafe { CStr::from_ptr(ftc_last_error()) }.to_str().unwrap().to_owned()
    }

    #[test]
    fn messages_are_kept_and_cut_at_a_character_boundary() {
        assert_eq!(last(), "");
        set_error(format_args!("bad `{}`", "k1[0]"));
        assert_eq!(last(), "bad `k1[0]`");
        let long = "é".repeat(400);
        set_error(format_args!("{long}"));
        let got = last();
        assert!(got.len() < CAPACITY && got.len() >= CAPACITY - 2, "{}", got.len());
        assert!(got.chars().all(|c| c == 'é'));
    }
}
