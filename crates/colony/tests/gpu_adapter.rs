//! `--backend gpu` names its adapter in the log and in summary.json, warns on a CPU
//! implementation, and prints no XDG_RUNTIME_DIR complaint when that variable is unset
//! (skipped without a Vulkan device unless COLONY_REQUIRE_GPU=1; lavapipe is one).

use std::process::Command;

mod common;
use common::{summary, write};

#[test]
fn the_gpu_run_names_its_adapter_and_is_quiet_without_xdg_runtime_dir() {
    let d = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_colony"))
        .args(["run", "--backend", "gpu", "--steps", "200", "--out", "g"])
        .current_dir(d.path())
        .env_remove("XDG_RUNTIME_DIR")
        .env("RUST_LOG", "warn")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    if !o.status.success() {
        if std::env::var("COLONY_REQUIRE_GPU").as_deref() == Ok("1") {
            panic!("COLONY_REQUIRE_GPU=1 but: {err}");
        }
        eprintln!("skipped: {err}");
        return;
    }
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("backend: gpu on "))
        .unwrap_or_else(|| panic!("no adapter line:\n{err}"));
    let s = summary(&d.path().join("g"));
    let dev = &s["device"];
    let name = dev["name"].as_str().unwrap();
    assert!(!name.is_empty() && line.contains(name), "{line} / {dev}");
    assert_eq!(dev["api"], "Vulkan");
    assert!(
        dev["driver"].is_string() && dev["device_type"].is_string(),
        "{dev}"
    );
    let cpu = dev["cpu_implementation"].as_bool().unwrap();
    assert_eq!(cpu, dev["device_type"] == "Cpu");
    // A CPU driver is said twice: in the adapter line and as a warning.
    assert_eq!(
        line.contains("a CPU implementation, not a GPU"),
        cpu,
        "{line}"
    );
    assert_eq!(
        err.contains("warning: ") && err.contains("is a CPU implementation of Vulkan"),
        cpu,
        "{err}"
    );
}

#[test]
fn a_cpu_run_records_no_device() {
    let d = tempfile::tempdir().unwrap();
    write(
        d.path(),
        "c.toml",
        "[run]\nsteps = 50\n[init]\nkind = \"disk\"\nradius = 3.0\n",
    );
    let o = Command::new(env!("CARGO_BIN_EXE_colony"))
        .args(["run", "c.toml", "--out", "c"])
        .current_dir(d.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&d.path().join("c"));
    assert!(s.get("device").is_none(), "{s}");
}
