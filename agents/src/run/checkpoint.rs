//! Checkpoints: a learner's tensors and state in one safetensors file, written atomically.
//!
//! Contract: [`Checkpoint::save`] writes the named tensors (weights, optimiser moments) and a
//! metadata header (format tag, algorithm, iteration, the learner's JSON state: RNG streams,
//! normalisation statistics, ...) to a temporary file beside the target, flushes it to disk and
//! renames it over the target, so a crash leaves the previous checkpoint whole.
//! The metadata is one key, [`META_KEY`], holding JSON (with each tensor's CRC-32), so equal
//! states give byte-identical files. [`Checkpoint::load`] refuses, naming the file and the
//! problem, a file that is not a regular file or larger than [`MAX_BYTES`] (checked before it is
//! read), truncated, not a safetensors file, not an hrigym checkpoint, of another algorithm,
//! with a tensor that fails its checksum or holds NaN or infinity, or with an iteration above
//! [`MAX_ITERATION`]: a corrupt file is never trained on or acted with. The file is standard
//! safetensors: Python's `safetensors.safe_open` reads it, metadata included.
//! [`RawCheckpoint`] reads a checkpoint without libtorch (the tensors as stored, convertible to
//! `f64` values); [`Checkpoint`] (feature `torch`) holds libtorch tensors and writes them.

#[cfg(feature = "torch")]
use std::collections::HashMap;
#[cfg(feature = "torch")]
use std::io::Write;
use std::path::{Path, PathBuf};

use safetensors::tensor::{Dtype, SafeTensors, View};
#[cfg(feature = "torch")]
use tch::{Kind, Tensor};

use crate::error::Error;
#[cfg(feature = "torch")]
use crate::run::Learner;

/// The format tag in every checkpoint's metadata.
pub const FORMAT: &str = "hrigym-checkpoint-1";

/// The safetensors metadata key holding the checkpoint's JSON header (format, algo,
/// iteration, state, each tensor's CRC-32).
pub const META_KEY: &str = "hrigym";

/// Largest checkpoint file read (bytes): far above any learner's state here, and a bound on what
/// a corrupt or hostile path (a link to `/dev/zero`) can make the reader allocate.
pub const MAX_BYTES: u64 = 1 << 30;

/// Largest iteration a checkpoint may claim.
pub const MAX_ITERATION: u64 = 1_000_000_000;

/// The CRC-32 of a tensor's stored bytes, as the metadata records it.
fn crc(data: &[u8]) -> String {
    format!("{:08x}", crc32fast::hash(data))
}

/// A learner's saved state.
#[cfg(feature = "torch")]
#[derive(Debug)]
pub struct Checkpoint {
    /// Algorithm name (`phase-ann`, ...).
    pub algo: String,
    /// Iterations completed.
    pub iteration: usize,
    /// Named tensors.
    pub tensors: Vec<(String, Tensor)>,
    /// Everything else, as JSON.
    pub state: serde_json::Value,
}

/// A learner's saved state as read from disk, without libtorch.
#[derive(Debug)]
pub struct RawCheckpoint {
    /// Algorithm name.
    pub algo: String,
    /// Iterations completed.
    pub iteration: usize,
    /// Named tensors, as stored.
    pub tensors: Vec<(String, Raw)>,
    /// Everything else, as JSON.
    pub state: serde_json::Value,
}

/// One stored tensor: element type, shape and little-endian bytes.
#[derive(Debug, Clone)]
pub struct Raw {
    dtype: Dtype,
    shape: Vec<usize>,
    data: Vec<u8>,
}

impl Raw {
    /// The shape.
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// The values as `f64` (exact for every stored type but 64-bit integers above 2^53).
    pub fn to_f64(&self) -> Result<Vec<f64>, String> {
        macro_rules! each {
            ($t:ty, $n:expr) => {
                self.data
                    .chunks_exact($n)
                    .map(|c| {
                        <$t>::from_le_bytes(c.try_into().expect("chunk of the type's size")) as f64
                    })
                    .collect()
            };
        }
        Ok(match self.dtype {
            Dtype::F32 => each!(f32, 4),
            Dtype::F64 => each!(f64, 8),
            Dtype::I64 => each!(i64, 8),
            Dtype::I32 => each!(i32, 4),
            Dtype::U8 => self.data.iter().map(|&b| f64::from(b)).collect(),
            d => {
                return Err(format!(
                    "element type {d:?}, which checkpoints do not store"
                ));
            }
        })
    }
}

impl View for &Raw {
    fn dtype(&self) -> Dtype {
        self.dtype
    }
    fn shape(&self) -> &[usize] {
        &self.shape
    }
    fn data(&self) -> std::borrow::Cow<'_, [u8]> {
        (&self.data[..]).into()
    }
    fn data_len(&self) -> usize {
        self.data.len()
    }
}

#[cfg(feature = "torch")]
fn raw(name: &str, t: &Tensor) -> Result<Raw, String> {
    let t = t.detach().contiguous();
    let dtype = match t.kind() {
        Kind::Float => Dtype::F32,
        Kind::Double => Dtype::F64,
        Kind::Int64 => Dtype::I64,
        Kind::Int => Dtype::I32,
        Kind::Uint8 => Dtype::U8,
        k => {
            return Err(format!(
                "tensor '{name}' has kind {k:?}, which checkpoints do not store"
            ));
        }
    };
    let numel = t.numel();
    let mut data = vec![0u8; numel * t.kind().elt_size_in_bytes()];
    t.f_copy_data_u8(&mut data, numel)
        .map_err(|e| format!("tensor '{name}': {e}"))?;
    Ok(Raw {
        dtype,
        shape: t.size().iter().map(|&s| s as usize).collect(),
        data,
    })
}

fn bad(path: &Path, message: impl Into<String>) -> Error {
    Error::path(path, message)
}

#[cfg(feature = "torch")]
impl Checkpoint {
    /// The tensor called `name`, if present (a shallow copy).
    pub fn tensor(&self, name: &str) -> Option<Tensor> {
        self.tensors
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t.shallow_clone())
    }

    /// Writes the checkpoint to `path` atomically; see the module docs.
    pub fn save(&self, path: &Path) -> Result<(), Error> {
        let raws = self
            .tensors
            .iter()
            .map(|(n, t)| raw(n, t).map(|r| (n.clone(), r)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| bad(path, e))?;
        // One metadata key, so the header (a hash map in safetensors) is written in one order
        // and equal states give byte-identical files.
        let crc32: serde_json::Map<String, serde_json::Value> = raws
            .iter()
            .map(|(n, r)| (n.clone(), serde_json::Value::from(crc(&r.data))))
            .collect();
        let header = serde_json::json!({
            "format": FORMAT,
            "algo": self.algo,
            "iteration": self.iteration,
            "state": self.state,
            "crc32": crc32,
        });
        let meta = HashMap::from([(META_KEY.to_string(), header.to_string())]);
        let bytes = safetensors::tensor::serialize(raws.iter().map(|(n, r)| (n, r)), &Some(meta))
            .map_err(|e| bad(path, format!("cannot serialise: {e}")))?;
        let tmp = tmp_path(path);
        let write = || -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            f.sync_all()?;
            std::fs::rename(&tmp, path)
        };
        write().map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            bad(path, format!("cannot write the checkpoint: {e}"))
        })
    }

    /// Reads a checkpoint of algorithm `algo`; see the module docs.
    pub fn load(path: &Path, algo: &str) -> Result<Self, Error> {
        RawCheckpoint::load(path, algo)?.into_tensors(path)
    }
}

impl RawCheckpoint {
    /// Reads a checkpoint of algorithm `algo`; see the module docs.
    pub fn load(path: &Path, algo: &str) -> Result<Self, Error> {
        let meta = std::fs::metadata(path).map_err(|e| bad(path, format!("cannot read: {e}")))?;
        if !meta.is_file() {
            return Err(bad(path, "is not a regular file"));
        }
        if meta.len() > MAX_BYTES {
            return Err(bad(
                path,
                format!(
                    "is {} bytes, more than a checkpoint's {MAX_BYTES}",
                    meta.len()
                ),
            ));
        }
        let mut bytes = Vec::with_capacity(meta.len() as usize);
        std::io::Read::read_to_end(
            &mut std::io::Read::take(
                std::fs::File::open(path).map_err(|e| bad(path, format!("cannot read: {e}")))?,
                MAX_BYTES + 1,
            ),
            &mut bytes,
        )
        .map_err(|e| bad(path, format!("cannot read: {e}")))?;
        if bytes.len() as u64 > MAX_BYTES {
            return Err(bad(
                path,
                format!("is more than a checkpoint's {MAX_BYTES} bytes"),
            ));
        }
        let st = SafeTensors::deserialize(&bytes).map_err(|e| {
            bad(
                path,
                format!("not a readable checkpoint (truncated or not safetensors): {e:?}"),
            )
        })?;
        let (_, header) = SafeTensors::read_metadata(&bytes)
            .map_err(|e| bad(path, format!("unreadable header: {e:?}")))?;
        let text = header
            .metadata()
            .as_ref()
            .and_then(|m| m.get(META_KEY))
            .ok_or_else(|| {
                bad(
                    path,
                    format!("has no '{META_KEY}' metadata: not an hrigym checkpoint"),
                )
            })?;
        let meta: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| bad(path, format!("metadata is not JSON: {e}")))?;
        let get = |k: &str| {
            meta.get(k).ok_or_else(|| {
                bad(
                    path,
                    format!("metadata lacks '{k}': not an hrigym checkpoint"),
                )
            })
        };
        let text_of = |k: &str| -> Result<String, Error> {
            get(k)?
                .as_str()
                .map(str::to_string)
                .ok_or_else(|| bad(path, format!("metadata '{k}' is not text")))
        };
        let format = text_of("format")?;
        if format != FORMAT {
            return Err(bad(
                path,
                format!("format '{format}', expected '{FORMAT}': not an hrigym checkpoint"),
            ));
        }
        let found = text_of("algo")?;
        if found != algo {
            return Err(bad(
                path,
                format!("is a checkpoint of '{found}', not of '{algo}'"),
            ));
        }
        let iteration = get("iteration")?
            .as_u64()
            .filter(|i| *i <= MAX_ITERATION)
            .ok_or_else(|| {
                bad(
                    path,
                    format!(
                        "metadata 'iteration' is not an iteration count in 0..={MAX_ITERATION}"
                    ),
                )
            })? as usize;
        let state = get("state")?.clone();
        // Checkpoints written before the checksums have none; every later one has one per tensor.
        let sums = meta.get("crc32").and_then(|v| v.as_object());
        let mut tensors: Vec<(String, Raw)> = Vec::new();
        for (n, v) in st.tensors() {
            let raw = Raw {
                dtype: v.dtype(),
                shape: v.shape().to_vec(),
                data: v.data().to_vec(),
            };
            if let Some(sums) = sums {
                let want = sums.get(&n).and_then(|s| s.as_str());
                if want != Some(crc(&raw.data).as_str()) {
                    return Err(bad(
                        path,
                        format!(
                            "tensor '{n}' does not match its checksum: the file is corrupt (was it edited or cut?)"
                        ),
                    ));
                }
            }
            if let Ok(values) = raw.to_f64()
                && values.iter().any(|x| !x.is_finite())
            {
                return Err(bad(
                    path,
                    format!("tensor '{n}' holds NaN or infinite values"),
                ));
            }
            tensors.push((n, raw));
        }
        if let Some(sums) = sums
            && let Some(missing) = sums.keys().find(|k| !tensors.iter().any(|(n, _)| n == *k))
        {
            return Err(bad(path, format!("tensor '{missing}' is missing")));
        }
        Ok(Self {
            algo: found,
            iteration,
            tensors,
            state,
        })
    }

    /// The values of tensor `name` as `f64`, or an error naming the file and the tensor.
    pub fn f64s(&self, path: &Path, name: &str) -> Result<Vec<f64>, Error> {
        self.raw(path, name)?
            .to_f64()
            .map_err(|e| bad(path, format!("tensor '{name}': {e}")))
    }

    /// Tensor `name` as stored, or an error naming the file and the tensor.
    pub fn raw(&self, path: &Path, name: &str) -> Result<&Raw, Error> {
        self.tensors
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, r)| r)
            .ok_or_else(|| bad(path, format!("has no tensor '{name}'")))
    }

    /// The same state with libtorch tensors.
    #[cfg(feature = "torch")]
    pub fn into_tensors(self, path: &Path) -> Result<Checkpoint, Error> {
        let tensors = self
            .tensors
            .into_iter()
            .map(|(n, r)| {
                let kind = match r.dtype {
                    Dtype::F32 => Kind::Float,
                    Dtype::F64 => Kind::Double,
                    Dtype::I64 => Kind::Int64,
                    Dtype::I32 => Kind::Int,
                    Dtype::U8 => Kind::Uint8,
                    d => return Err(bad(path, format!("tensor '{n}': element type {d:?}"))),
                };
                let shape: Vec<i64> = r.shape.iter().map(|&s| s as i64).collect();
                Tensor::f_from_data_size(&r.data, &shape, kind)
                    .map(|t| (n.clone(), t))
                    .map_err(|e| bad(path, format!("tensor '{n}': {e}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Checkpoint {
            algo: self.algo,
            iteration: self.iteration,
            tensors,
            state: self.state,
        })
    }
}

/// The temporary file a write goes to before its rename (a [`hrigym_sim::partial`]).
pub fn tmp_path(path: &Path) -> PathBuf {
    hrigym_sim::partial::partial_path(path, "")
}

#[cfg(feature = "torch")]
/// Writes `learner`'s whole state at `iteration` to checkpoint file `path` (atomically).
pub fn write_checkpoint<L: Learner>(
    path: &Path,
    learner: &L,
    iteration: usize,
) -> Result<(), Error> {
    Checkpoint {
        algo: L::ALGO.to_string(),
        iteration,
        tensors: learner.tensors(),
        state: learner.state(),
    }
    .save(path)
}
