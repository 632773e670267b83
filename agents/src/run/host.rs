//! The machine each `hrigym train` invocation of a run ran on: the run folder's `hosts.jsonl`.
//!
//! Contract: [`Host::current`] describes this process's CPU: its model name (`/proc/cpuinfo`
//! where there is one, `"unknown"` elsewhere), the vector extensions that libtorch's and MKL's
//! kernels are chosen by (x86-64: `avx2`, `fma`, `avx512f`; none listed elsewhere), the logical
//! core count, libtorch's thread count and the two environment variables that override that
//! choice (`ATEN_CPU_CAPABILITY`, `MKL_CBWR`, `None` when unset). [`record`] appends one line per
//! invocation, with the iteration it started from, and returns a note when the previous
//! invocation's kernels may have rounded otherwise ([`Host::same_numerics`] false).
//!
//! Why it is kept: the same seed on the same machine gives bit-identical runs, but the kernels
//! those libraries pick for another CPU (or under those variables) round differently in the last
//! bits (measured: `ATEN_CPU_CAPABILITY=default`, `MKL_CBWR=AVX2` or `MKL_CBWR=COMPATIBLE` each
//! change a PPO run's first-iteration metrics at the 1e-8 relative level), and a long RL run
//! amplifies that into another curve. The file says which machine produced which iterations.

use std::io::Write;
use std::path::Path;

use crate::error::Error;

/// The file name inside a run folder.
pub const HOSTS_FILE: &str = "hosts.jsonl";

/// One invocation's machine.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Host {
    /// The iteration this invocation started from (0 for a new run).
    pub iteration: usize,
    /// The CPU's model name.
    pub cpu: String,
    /// The vector extensions present among those the kernels dispatch on.
    pub vector_extensions: Vec<String>,
    /// Logical cores available to the process.
    pub logical_cores: usize,
    /// libtorch's intra-op thread count in force.
    pub torch_threads: i32,
    /// `ATEN_CPU_CAPABILITY` if set.
    pub aten_cpu_capability: Option<String>,
    /// `MKL_CBWR` if set.
    pub mkl_cbwr: Option<String>,
    /// hrigym's version.
    pub hrigym: String,
}

impl Host {
    /// This process's machine, for an invocation starting at `iteration`.
    pub fn current(iteration: usize, torch_threads: i32) -> Self {
        Self {
            iteration,
            cpu: cpu_model(),
            vector_extensions: vector_extensions(),
            logical_cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
            torch_threads,
            aten_cpu_capability: std::env::var("ATEN_CPU_CAPABILITY").ok(),
            mkl_cbwr: std::env::var("MKL_CBWR").ok(),
            hrigym: env!("CARGO_PKG_VERSION").to_string(),
        }
    }

    /// What [`Host::same_numerics`] compares, for a message.
    fn kernels(&self) -> String {
        format!(
            "{} ({}, torch_threads {}, ATEN_CPU_CAPABILITY {:?}, MKL_CBWR {:?})",
            self.cpu,
            self.vector_extensions.join(" "),
            self.torch_threads,
            self.aten_cpu_capability,
            self.mkl_cbwr
        )
    }

    /// Whether libtorch and MKL pick the same kernels here as on `other`: the same CPU model,
    /// vector extensions, thread count and overrides (the core count and version do not enter).
    pub fn same_numerics(&self, other: &Host) -> bool {
        self.cpu == other.cpu
            && self.vector_extensions == other.vector_extensions
            && self.torch_threads == other.torch_threads
            && self.aten_cpu_capability == other.aten_cpu_capability
            && self.mkl_cbwr == other.mkl_cbwr
    }
}

/// The CPU model name from `/proc/cpuinfo`, or `"unknown"`.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".to_string())
}

/// The dispatch-relevant vector extensions this CPU has.
fn vector_extensions() -> Vec<String> {
    #[allow(unused_mut)]
    let mut v: Vec<String> = Vec::new();
    #[cfg(target_arch = "x86_64")]
    {
        for (name, has) in [
            ("avx2", std::arch::is_x86_feature_detected!("avx2")),
            ("fma", std::arch::is_x86_feature_detected!("fma")),
            ("avx512f", std::arch::is_x86_feature_detected!("avx512f")),
        ] {
            if has {
                v.push(name.to_string());
            }
        }
    }
    v
}

/// Reads a run folder's `hosts.jsonl` (empty when the run predates it); a malformed line is an
/// error naming the file and line.
pub fn read_hosts(dir: &Path) -> Result<Vec<Host>, Error> {
    let path = dir.join(HOSTS_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(Error::path(&path, e.to_string())),
    };
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| Error::path(&path, format!("line {}: {e}", i + 1)))
        })
        .collect()
}

/// Appends `host` to run folder `dir`'s `hosts.jsonl`; returns a note for the user when the
/// previous invocation ran with other kernels (a resume there continues, but its curve is no
/// longer bit-identical to a straight run on either machine).
pub fn record(dir: &Path, host: &Host) -> Result<Option<String>, Error> {
    let previous = read_hosts(dir)?;
    let path = dir.join(HOSTS_FILE);
    let line = serde_json::to_string(host).map_err(|e| Error::path(&path, e.to_string()))?;
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&path)
        .map_err(|e| Error::path(&path, e.to_string()))?;
    writeln!(f, "{line}")
        .and_then(|_| f.flush())
        .map_err(|e| Error::path(&path, e.to_string()))?;
    Ok(previous.last().filter(|p| !p.same_numerics(host)).map(|p| {
        format!(
            "note: iterations from {} ran on {}; this machine is {}: libtorch and MKL may \
                 round otherwise, so the resumed curve is not bit-identical to a straight run ({})",
            p.iteration,
            p.kernels(),
            host.kernels(),
            path.display()
        )
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resume_on_other_kernels_is_noted_and_every_invocation_is_kept() {
        let dir = tempfile::tempdir().unwrap();
        let here = Host::current(0, 1);
        assert!(record(dir.path(), &here).unwrap().is_none(), "a new run");
        let again = Host::current(20, 1);
        assert!(
            record(dir.path(), &again).unwrap().is_none(),
            "same machine"
        );
        let other = Host {
            mkl_cbwr: Some("COMPATIBLE".into()),
            ..Host::current(30, 1)
        };
        let note = record(dir.path(), &other).unwrap().expect("a note");
        assert!(
            note.contains("iterations from 20") && note.contains("COMPATIBLE"),
            "{note}"
        );
        let threads = Host::current(40, 2);
        assert!(record(dir.path(), &threads).unwrap().is_some());
        let hosts = read_hosts(dir.path()).unwrap();
        assert_eq!(
            hosts.iter().map(|h| h.iteration).collect::<Vec<_>>(),
            [0, 20, 30, 40]
        );
        assert_eq!(hosts[0], here);
        std::fs::write(dir.path().join(HOSTS_FILE), "{\"iteration\": 1}\n").unwrap();
        let e = read_hosts(dir.path()).unwrap_err().to_string();
        assert!(e.contains("hosts.jsonl") && e.contains("line 1"), "{e}");
    }
}
