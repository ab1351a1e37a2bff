//! Checkpoint files. A checkpoint is a directory: `online.safetensors` and `target.safetensors`
//! (tensors named as PyTorch names them, so `load_state_dict` takes them as they are),
//! `playing.safetensors` in runs whose playing network is an average of the online weights (what
//! evaluation then loads; `policy.safetensors` in checkpoints written before 2026-12-25),
//! `optimizer.safetensors.zst` (the training state: Adam's moments and the replay buffer's
//! contents, in the checkpoints that a run can resume from; safetensors compressed by zstd, about
//! an eighth of its size, since most of a transition's floats are small whole numbers), and
//! `checkpoint.json`, the sidecar with the architecture, the progress and whatever the trainer
//! stores. The directory is written under a temporary name and renamed, so a reader never sees
//! half of one.

use crate::network::{validate_hidden_units, Architecture, QNetwork, Shape, PAPER_HIDDEN_UNITS};
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};
use tch::Tensor;
use thiserror::Error;

pub const ONLINE_FILE: &str = "online.safetensors";
pub const TARGET_FILE: &str = "target.safetensors";
pub const PLAYING_FILE: &str = "playing.safetensors";
/// The playing network's file in checkpoints written before it took the name (still read).
pub const EARLIER_PLAYING_FILE: &str = "policy.safetensors";
pub const STATE_FILE: &str = "optimizer.safetensors.zst";
/// The training state as checkpoints before compression held it (read, not written).
const UNCOMPRESSED_STATE_FILE: &str = "optimizer.safetensors";
/// zstd's level for the training state: its fastest, already an eighth of the size.
const STATE_COMPRESSION_LEVEL: i32 = 1;
pub const SIDECAR_FILE: &str = "checkpoint.json";
/// Bumped whenever the files change meaning.
pub const CHECKPOINT_FORMAT: u32 = 1;

#[derive(Debug, Error)]
pub enum CheckpointError {
    #[error("checkpoint {path}: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("checkpoint file {path}")]
    Io { path: PathBuf, source: std::io::Error },
}

fn invalid(path: &Path, message: impl Into<String>) -> CheckpointError {
    CheckpointError::Invalid { path: path.to_path_buf(), message: message.into() }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError + '_ {
    move |source| CheckpointError::Io { path: path.to_path_buf(), source }
}

/// The sidecar: the format, the network's shape and the trainer's own record.
#[derive(Debug, Serialize, serde::Deserialize)]
pub struct Sidecar<T> {
    pub format: u32,
    pub architecture: Architecture,
    /// The hidden layers' width (checkpoints from before it was recorded: the paper's).
    #[serde(default = "paper_hidden_units")]
    pub hidden_units: i64,
    pub parameter_count: i64,
    pub has_target: bool,
    #[serde(flatten)]
    pub record: T,
}

fn paper_hidden_units() -> i64 {
    PAPER_HIDDEN_UNITS
}

impl<T> Sidecar<T> {
    /// The shape of the networks the checkpoint holds.
    pub fn shape(&self) -> Shape {
        Shape { architecture: self.architecture, hidden_units: self.hidden_units }
    }
}

pub struct CheckpointContents<'a, T> {
    pub online: &'a QNetwork,
    pub target: Option<&'a QNetwork>,
    /// The network that plays, where it is not the online one (an average of its weights).
    pub playing: Option<&'a QNetwork>,
    /// The training state's named tensors (optimizer state, replay buffer), if this checkpoint
    /// holds it.
    pub state: Option<Vec<(String, Tensor)>>,
    pub record: &'a T,
}

/// Whether a checkpoint holds the training state, which resuming needs.
pub fn has_training_state(directory: &Path) -> bool {
    [STATE_FILE, UNCOMPRESSED_STATE_FILE].iter().any(|file| directory.join(file).is_file())
}

/// Removes a checkpoint's training state (Adam's moments and the replay buffer), keeping its
/// networks and sidecar, which is all that evaluation reads. A checkpoint without it can be
/// evaluated but not resumed from.
pub fn drop_training_state(directory: &Path) -> Result<(), CheckpointError> {
    for file in [STATE_FILE, UNCOMPRESSED_STATE_FILE] {
        let path = directory.join(file);
        match std::fs::remove_file(&path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(io(&path)(e)),
            _ => {}
        }
    }
    Ok(())
}

/// Writes a checkpoint directory atomically (temporary directory, then rename).
pub fn save<T: Serialize>(
    directory: &Path,
    contents: &CheckpointContents<'_, T>,
) -> Result<(), CheckpointError> {
    let parent = directory.parent().ok_or_else(|| invalid(directory, "has no parent directory"))?;
    std::fs::create_dir_all(parent).map_err(io(parent))?;
    let name = directory.file_name().ok_or_else(|| invalid(directory, "has no name"))?;
    let staging = parent.join(format!(".{}.partial", name.to_string_lossy()));
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(io(&staging))?;
    }
    std::fs::create_dir_all(&staging).map_err(io(&staging))?;
    // A write that fails (a full disk) leaves no staging behind; the checkpoints already there
    // are untouched.
    if let Err(error) = write_staging(&staging, contents) {
        let _ = std::fs::remove_dir_all(&staging);
        return Err(error);
    }
    if directory.exists() {
        std::fs::remove_dir_all(directory).map_err(io(directory))?;
    }
    std::fs::rename(&staging, directory).map_err(io(directory))?;
    Ok(())
}

/// Adds the training state to a checkpoint saved without it: written under a temporary name in
/// the directory and renamed, so the checkpoint is resumable only once the whole state is there.
/// The learner calls it from a thread of its own while training goes on.
pub fn save_state(directory: &Path, state: &[(String, Tensor)]) -> Result<(), CheckpointError> {
    let staging = directory.join(format!(".{STATE_FILE}.partial"));
    if let Err(error) = write_state_file(state, &staging) {
        let _ = std::fs::remove_file(&staging);
        return Err(error);
    }
    let path = directory.join(STATE_FILE);
    std::fs::rename(&staging, &path).map_err(io(&path))
}

/// Writes the training state to `path` compressed: the safetensors file beside it first, then
/// compressed into `path` and removed.
fn write_state_file(state: &[(String, Tensor)], path: &Path) -> Result<(), CheckpointError> {
    let state: Vec<(&str, Tensor)> = state
        .iter()
        .map(|(name, tensor)| (name.as_str(), tensor.to_device(tch::Device::Cpu)))
        .collect();
    let plain = path.with_extension("plain");
    let written = Tensor::write_safetensors(&state, &plain)
        .map_err(|e| invalid(&plain, e.to_string()))
        .and_then(|()| {
            let mut from = std::fs::File::open(&plain).map_err(io(&plain))?;
            let mut into = std::io::BufWriter::new(std::fs::File::create(path).map_err(io(path))?);
            zstd::stream::copy_encode(&mut from, &mut into, STATE_COMPRESSION_LEVEL)
                .map_err(io(path))?;
            std::io::Write::flush(&mut into).map_err(io(path))
        });
    let _ = std::fs::remove_file(&plain);
    written
}

/// Writes every file of a checkpoint into `staging`.
fn write_staging<T: Serialize>(
    staging: &Path,
    contents: &CheckpointContents<'_, T>,
) -> Result<(), CheckpointError> {
    let write_network = |network: &QNetwork, file: &str| {
        let path = staging.join(file);
        let on_cpu: Vec<(&str, Tensor)> = network
            .named_parameters()
            .into_iter()
            .map(|(name, view)| (name, view.to_device(tch::Device::Cpu)))
            .collect();
        Tensor::write_safetensors(&on_cpu, &path).map_err(|e| invalid(&path, e.to_string()))
    };
    write_network(contents.online, ONLINE_FILE)?;
    if let Some(target) = contents.target {
        write_network(target, TARGET_FILE)?;
    }
    if let Some(playing) = contents.playing {
        write_network(playing, PLAYING_FILE)?;
    }
    if let Some(state) = &contents.state {
        write_state_file(state, &staging.join(STATE_FILE))?;
    }
    let sidecar = Sidecar {
        format: CHECKPOINT_FORMAT,
        architecture: contents.online.architecture(),
        hidden_units: contents.online.shape().hidden_units,
        parameter_count: contents.online.shape().parameter_count(),
        has_target: contents.target.is_some(),
        record: contents.record,
    };
    let sidecar_path = staging.join(SIDECAR_FILE);
    let json =
        serde_json::to_vec_pretty(&sidecar).map_err(|e| invalid(&sidecar_path, e.to_string()))?;
    std::fs::write(&sidecar_path, json).map_err(io(&sidecar_path))?;
    Ok(())
}

/// Reads the sidecar of a checkpoint directory.
pub fn read_sidecar<T: DeserializeOwned>(directory: &Path) -> Result<Sidecar<T>, CheckpointError> {
    let path = directory.join(SIDECAR_FILE);
    let bytes = std::fs::read(&path).map_err(io(&path))?;
    let sidecar: Sidecar<T> = serde_json::from_slice(&bytes)
        .map_err(|e| invalid(&path, format!("unreadable sidecar: {e}")))?;
    if sidecar.format != CHECKPOINT_FORMAT {
        return Err(invalid(
            &path,
            format!("format {} (this build reads {CHECKPOINT_FORMAT})", sidecar.format),
        ));
    }
    validate_hidden_units(sidecar.hidden_units).map_err(|problem| invalid(&path, problem))?;
    if sidecar.parameter_count != sidecar.shape().parameter_count() {
        return Err(invalid(&path, "parameter count does not match the architecture"));
    }
    Ok(sidecar)
}

/// Loads a network file into `network`, checking every name, shape and value.
pub fn load_network(path: &Path, network: &mut QNetwork) -> Result<(), CheckpointError> {
    let tensors = Tensor::read_safetensors(path)
        .map_err(|e| invalid(path, format!("not a safetensors file: {e}")))?;
    let mut by_name: std::collections::HashMap<String, Tensor> = tensors.into_iter().collect();
    let mut flat = Vec::with_capacity(network.shape().parameter_count() as usize);
    for slot in network.layout().to_vec() {
        let tensor = by_name.remove(slot.name).ok_or_else(|| {
            invalid(
                path,
                format!("missing tensor {} for a {:?} network", slot.name, network.shape()),
            )
        })?;
        if tensor.size() != slot.shape {
            return Err(invalid(
                path,
                format!("{} has shape {:?}, expected {:?}", slot.name, tensor.size(), slot.shape),
            ));
        }
        flat.extend(crate::cpu::cpu_floats(&tensor.to_kind(tch::Kind::Float)));
    }
    if let Some(extra) = by_name.keys().next() {
        return Err(invalid(
            path,
            format!("unexpected tensor {extra}: not a {:?} network", network.shape()),
        ));
    }
    network.load_flat(&flat).map_err(|problem| invalid(path, problem.0))
}

/// Loads the further named tensors of a checkpoint (its training state, compressed or, in a
/// checkpoint from before compression, not).
pub fn load_state(
    directory: &Path,
) -> Result<std::collections::HashMap<String, Tensor>, CheckpointError> {
    let uncompressed = directory.join(UNCOMPRESSED_STATE_FILE);
    let (path, plain) = match uncompressed.is_file() {
        true => (uncompressed.clone(), None),
        false => {
            let path = directory.join(STATE_FILE);
            let plain = directory.join(format!(".{UNCOMPRESSED_STATE_FILE}.reading"));
            let decoded = std::fs::File::open(&path).map_err(io(&path)).and_then(|compressed| {
                let mut into = std::fs::File::create(&plain).map_err(io(&plain))?;
                zstd::stream::copy_decode(compressed, &mut into)
                    .map_err(|e| invalid(&path, format!("not a zstd stream: {e}")))
            });
            if let Err(error) = decoded {
                let _ = std::fs::remove_file(&plain);
                return Err(error);
            }
            (path, Some(plain))
        }
    };
    let tensors = Tensor::read_safetensors(plain.as_ref().unwrap_or(&path));
    if let Some(plain) = &plain {
        let _ = std::fs::remove_file(plain);
    }
    let tensors = tensors.map_err(|e| invalid(&path, format!("not a safetensors file: {e}")))?;
    Ok(tensors.into_iter().collect())
}

/// The checkpoint directory named by `path`: the directory itself, or the one holding the file.
pub fn checkpoint_directory(path: &Path) -> &Path {
    if path.is_dir() {
        path
    } else {
        path.parent().unwrap_or(Path::new("."))
    }
}

/// The network a checkpoint plays with: from a directory, its `playing.safetensors` where it has
/// one, else its `online.safetensors`; or the network file named.
pub fn load_playing_network(path: &Path) -> Result<QNetwork, CheckpointError> {
    if !path.exists() {
        return Err(invalid(path, "does not exist"));
    }
    let directory = checkpoint_directory(path);
    let sidecar: Sidecar<serde_json::Value> = read_sidecar(directory)?;
    let mut network = QNetwork::zeros(sidecar.shape(), tch::Device::Cpu);
    let file = match path.is_dir() {
        true => playing_file(directory),
        false => path.to_path_buf(),
    };
    load_network(&file, &mut network)?;
    Ok(network)
}

/// The file of the network a checkpoint directory plays with.
pub fn playing_file(directory: &Path) -> PathBuf {
    averaged_file(directory).unwrap_or_else(|| directory.join(ONLINE_FILE))
}

/// The file of a checkpoint's averaged playing network, where it has one (under either name).
pub fn averaged_file(directory: &Path) -> Option<PathBuf> {
    [PLAYING_FILE, EARLIER_PLAYING_FILE]
        .map(|name| directory.join(name))
        .into_iter()
        .find(|file| file.is_file())
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::Device;

    #[derive(Debug, Serialize, serde::Deserialize, PartialEq)]
    struct Progress {
        matches: u64,
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("tennis-dqn-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn round_trip_and_refusals() {
        let online = QNetwork::new(Shape::paper(Architecture::Dueling), 3, Device::Cpu);
        let target = QNetwork::new(Shape::paper(Architecture::Dueling), 4, Device::Cpu);
        let root = scratch("round-trip");
        let directory = root.join("match-00100");
        let state = vec![("adam.steps".to_string(), Tensor::from_slice(&[7i64]))];
        save(
            &directory,
            &CheckpointContents {
                online: &online,
                target: Some(&target),
                playing: None,
                state: Some(state),
                record: &Progress { matches: 100 },
            },
        )
        .unwrap();
        let sidecar: Sidecar<Progress> = read_sidecar(&directory).unwrap();
        assert_eq!(sidecar.record, Progress { matches: 100 });
        assert!(sidecar.has_target);
        let loaded = load_playing_network(&directory.join(ONLINE_FILE)).unwrap();
        assert_eq!(loaded.to_flat_vec(), online.to_flat_vec());
        let mut target_again = QNetwork::zeros(Shape::paper(Architecture::Dueling), Device::Cpu);
        load_network(&directory.join(TARGET_FILE), &mut target_again).unwrap();
        assert_eq!(target_again.to_flat_vec(), target.to_flat_vec());
        assert_eq!(load_state(&directory).unwrap()["adam.steps"].int64_value(&[0]), 7);
        assert!(!root.join(".match-00100.partial").exists());
        assert!(has_training_state(&directory));
        // Networks only: evaluable, not resumable.
        let networks_only = root.join("match-00200");
        let record = Progress { matches: 200 };
        let contents = CheckpointContents {
            online: &online,
            target: None,
            playing: None,
            state: None,
            record: &record,
        };
        save(&networks_only, &contents).unwrap();
        assert!(!has_training_state(&networks_only));
        assert_eq!(
            load_playing_network(&networks_only).unwrap().to_flat_vec(),
            online.to_flat_vec()
        );
        // With an averaged playing network, the directory plays it; the online file stays loadable.
        let averaged = root.join("match-00300");
        let playing = QNetwork::new(Shape::paper(Architecture::Dueling), 5, Device::Cpu);
        save(&averaged, &CheckpointContents { playing: Some(&playing), ..contents }).unwrap();
        assert_eq!(load_playing_network(&averaged).unwrap().to_flat_vec(), playing.to_flat_vec());
        let online_file = averaged.join(ONLINE_FILE);
        assert_eq!(load_playing_network(&online_file).unwrap().to_flat_vec(), online.to_flat_vec());
        // A checkpoint written before the file took its name still plays its average.
        std::fs::rename(averaged.join(PLAYING_FILE), averaged.join(EARLIER_PLAYING_FILE)).unwrap();
        assert_eq!(load_playing_network(&averaged).unwrap().to_flat_vec(), playing.to_flat_vec());

        // A network file of another architecture is refused by name.
        let mut plain = QNetwork::zeros(Shape::paper(Architecture::Plain), Device::Cpu);
        let message =
            load_network(&directory.join(ONLINE_FILE), &mut plain).unwrap_err().to_string();
        assert!(message.contains("missing tensor out.weight"), "{message}");
        // A network of another width is saved with its width and refused by shape elsewhere.
        let narrow = Shape { architecture: Architecture::PointDueling, hidden_units: 64 };
        let narrow_online = QNetwork::new(narrow, 6, Device::Cpu);
        let narrow_directory = root.join("match-00400");
        let narrow_contents = CheckpointContents {
            online: &narrow_online,
            target: None,
            playing: None,
            state: None,
            record: &record,
        };
        save(&narrow_directory, &narrow_contents).unwrap();
        let loaded = load_playing_network(&narrow_directory).unwrap();
        assert_eq!(loaded.shape(), narrow);
        assert_eq!(loaded.to_flat_vec(), narrow_online.to_flat_vec());
        let mut wide = QNetwork::zeros(Shape::paper(Architecture::PointDueling), Device::Cpu);
        let message =
            load_network(&narrow_directory.join(ONLINE_FILE), &mut wide).unwrap_err().to_string();
        assert!(message.contains("fc1.weight has shape [64, 18]"), "{message}");
        // A truncated file is refused.
        let online_path = directory.join(ONLINE_FILE);
        let bytes = std::fs::read(&online_path).unwrap();
        std::fs::write(&online_path, &bytes[..bytes.len() / 2]).unwrap();
        let message = load_playing_network(&online_path).unwrap_err().to_string();
        assert!(message.contains("not a safetensors file"), "{message}");
        // A broken sidecar is refused.
        std::fs::write(directory.join(SIDECAR_FILE), b"{\"format\": 1").unwrap();
        let message = load_playing_network(&directory).unwrap_err().to_string();
        assert!(message.contains("unreadable sidecar"), "{message}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
