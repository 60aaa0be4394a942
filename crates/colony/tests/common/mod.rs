//! Helpers shared by the command-line tests that run the `colony` binary.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The binary under test, with plain warnings only.
pub fn colony() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_colony"));
    c.env("RUST_LOG", "warn");
    c
}

/// Runs `c`, asserts success and returns its stderr.
pub fn ok(c: &mut Command) -> String {
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{c:?} failed:\n{err}");
    err
}

pub fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}
