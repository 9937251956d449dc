//! Backend choice for `--backend cpu|gpu|auto` and `--adapter NAME`.
//!
//! # The `auto` rule
//! 1. A hardware GPU (discrete, integrated or virtual adapter; with `SHADER_F64` when f64 is
//!    asked for) is taken when one exists and its device opens and the shader builds.
//! 2. Otherwise the CPU path is taken, even when a software adapter (Mesa lavapipe/llvmpipe)
//!    exists: the software adapter runs the same shader on the same cores through a JIT, and
//!    on this project's 2-core reference machine (AMD EPYC, Mesa 22.3.6 llvmpipe, LLVM 15)
//!    the native CPU path was 2-3x faster on the benchmark workload (S = 128, 16384
//!    trajectories, 200 periods), measured per CPU-second of the process: CPU blocked
//!    9.8e8 / 6.2e8 (f32 without / with Lyapunov), 7.8e8 / 4.6e8 (f64); lavapipe, 4 lanes,
//!    4.0e8 / 3.1e8 (f32), 3.2e8 / 2.3e8 (f64) trajectory-steps per CPU-second
//!    (`benches/gpu_ensemble.rs` with `GEARWEAR_BENCH_CPU=1` gives the wall-clock figures).
//!    An explicit `--adapter NAME` with `auto` uses that adapter, software or not.
//! 3. If the chosen GPU fails later (a lost device, a failed submission), the `auto` backend
//!    re-solves the problem on the CPU and prints a warning instead of failing the run (the
//!    progress count then starts again from zero for that problem).
//!
//! `gpu` never falls back: no adapter, no f64, a shader that fails to build or a lost device is
//! an [`Error::Gpu`] with what to do about it.
//!
//! # Without the `gpu` cargo feature
//! `gpu` is an [`Error::Gpu`] saying that the backend is not compiled in ([`GPU_NOT_COMPILED_IN`]),
//! and `auto` is the CPU path.

use super::cpu::CpuBackend;
#[cfg(feature = "gpu")]
use super::gpu::{list_adapters, GpuBackend, GpuOptions};
use super::Backend;
#[cfg(feature = "gpu")]
use super::{EnsembleSolution, Progress};
#[cfg(feature = "gpu")]
use crate::dynamics::EnsembleProblem;
use crate::dynamics::Precision;
use crate::error::{Error, Result};
#[cfg(feature = "gpu")]
use std::sync::atomic::{AtomicBool, Ordering};

/// Which backend the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BackendKind {
    /// The CPU path (rayon, vectorised).
    Cpu,
    /// A wgpu adapter; an error when none is usable.
    Gpu,
    /// A hardware GPU when there is one, else the CPU path (see the module docs).
    #[default]
    Auto,
}

impl std::str::FromStr for BackendKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "cpu" => Ok(BackendKind::Cpu),
            "gpu" => Ok(BackendKind::Gpu),
            "auto" => Ok(BackendKind::Auto),
            _ => Err(Error::invalid("--backend", s, "cpu, gpu or auto")),
        }
    }
}

impl std::fmt::Display for BackendKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            BackendKind::Cpu => "cpu",
            BackendKind::Gpu => "gpu",
            BackendKind::Auto => "auto",
        })
    }
}

/// A boxed backend as the runners hold it.
pub type DynBackend = Box<dyn Backend + Send + Sync>;

/// What `--backend gpu` says in a build without the `gpu` cargo feature.
pub const GPU_NOT_COMPILED_IN: &str =
    "the GPU backend is not compiled into this build (it was built without the \
     `gpu` cargo feature); rebuild gearwear with its default features, or use --backend cpu";

/// Open the GPU backend and build the shader `precision` needs (both Lyapunov variants are
/// cheap to build later; building one now surfaces shader and device errors up front).
#[cfg(feature = "gpu")]
fn open_gpu(adapter: Option<&str>, precision: Precision) -> Result<GpuBackend> {
    let options = GpuOptions {
        adapter: adapter.map(str::to_string),
        ..GpuOptions::default()
    };
    let gpu = GpuBackend::new(options, precision == Precision::F64)?;
    gpu.prepare(crate::dynamics::ModelKind::Study, precision, true)?;
    Ok(gpu)
}

/// Choose the backend for `kind`, `--adapter` substring `adapter` and `precision`. Returns the
/// backend and, when `auto` had to fall back from a GPU it tried, a warning saying why.
pub fn select_backend(
    kind: BackendKind,
    adapter: Option<&str>,
    precision: Precision,
) -> Result<(DynBackend, Option<String>)> {
    match kind {
        BackendKind::Cpu => Ok((Box::new(CpuBackend::new()), None)),
        #[cfg(not(feature = "gpu"))]
        BackendKind::Gpu => {
            let _ = (adapter, precision);
            Err(Error::Gpu(GPU_NOT_COMPILED_IN.into()))
        }
        #[cfg(not(feature = "gpu"))]
        BackendKind::Auto => Ok((Box::new(CpuBackend::new()), None)),
        #[cfg(feature = "gpu")]
        BackendKind::Gpu => Ok((Box::new(open_gpu(adapter, precision)?), None)),
        #[cfg(feature = "gpu")]
        BackendKind::Auto => {
            let wanted = adapter.is_some()
                || list_adapters()
                    .iter()
                    .any(|a| a.hardware && (precision == Precision::F32 || a.shader_f64));
            if !wanted {
                return Ok((Box::new(CpuBackend::new()), None));
            }
            match open_gpu(adapter, precision) {
                Ok(gpu) => Ok((
                    Box::new(AutoBackend {
                        gpu,
                        cpu: CpuBackend::new(),
                        fell_back: AtomicBool::new(false),
                    }),
                    None,
                )),
                Err(e) => Ok((
                    Box::new(CpuBackend::new()),
                    Some(format!("GPU unavailable ({e}); using the CPU path")),
                )),
            }
        }
    }
}

/// `auto` on a GPU: solves on the GPU and, if the GPU fails, once more on the CPU (with a
/// warning on stderr); after a failure every later solve goes to the CPU directly.
#[cfg(feature = "gpu")]
struct AutoBackend {
    gpu: GpuBackend,
    cpu: CpuBackend,
    fell_back: AtomicBool,
}

#[cfg(feature = "gpu")]
impl Backend for AutoBackend {
    fn name(&self) -> String {
        if self.fell_back.load(Ordering::Relaxed) {
            self.cpu.name()
        } else {
            self.gpu.name()
        }
    }

    fn solve(&self, problem: &EnsembleProblem, progress: Progress) -> Result<EnsembleSolution> {
        if !self.fell_back.load(Ordering::Relaxed) {
            match self.gpu.solve(problem, progress) {
                Err(Error::Gpu(m)) => {
                    self.fell_back.store(true, Ordering::Relaxed);
                    eprintln!("warning: {m}; continuing on the CPU path");
                }
                other => return other,
            }
        }
        self.cpu.solve(problem, progress)
    }

    fn leaves_host_idle(&self) -> bool {
        !self.fell_back.load(Ordering::Relaxed) && self.gpu.leaves_host_idle()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_parse_and_print() {
        for k in [BackendKind::Cpu, BackendKind::Gpu, BackendKind::Auto] {
            assert_eq!(k.to_string().parse::<BackendKind>().unwrap(), k);
        }
        assert!("cuda".parse::<BackendKind>().is_err());
    }

    #[test]
    fn cpu_is_always_available() {
        let (b, w) = select_backend(BackendKind::Cpu, None, Precision::F64).unwrap();
        assert!(b.name().starts_with("cpu"));
        assert!(w.is_none());
    }
}
