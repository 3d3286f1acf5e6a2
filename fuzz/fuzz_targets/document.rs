//! Arbitrary bytes, read as UTF-8 text, through `document::parse` and, when
//! that accepts them, `document::run`: no panic, one place-naming line per
//! problem, and only finite numbers (no kernel error born of a NaN) out.
//!
//! ```text
//! cargo +nightly fuzz run document fuzz/corpus/document fuzz/seeds/document -- -dict=fuzz/document.dict
//! ```
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    bezclip_fuzz::check_document_bytes(data);
});
