//! A checkpoint into a full filesystem: a small tmpfs holds the run (root only; skipped with a
//! message elsewhere). The learner stops with a clear error naming the full disk, the checkpoints
//! already written stay intact and load, no half-written checkpoint is left, and once there is
//! room again `--resume` finishes the run from the last good checkpoint.

use std::path::{Path, PathBuf};
use std::process::Command;
use tennis_e2e::{binary, scratch};

/// A tmpfs mounted on a directory of the scratch area; unmounted when dropped.
struct Tmpfs {
    mount_point: PathBuf,
}

impl Tmpfs {
    fn mount(dir: &Path, size: &str) -> Option<Tmpfs> {
        let mount_point = dir.join("small-disk");
        std::fs::create_dir_all(&mount_point).ok()?;
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tennis-full-disk"])
            .arg(&mount_point)
            .stderr(std::process::Stdio::null())
            .status()
            .ok()?;
        status.success().then_some(Tmpfs { mount_point })
    }

    fn resize(&self, size: &str) {
        let status = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.mount_point)
            .status()
            .unwrap();
        assert!(status.success(), "remount");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.mount_point).status();
    }
}

fn learner(runs: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(binary("tennis-learner"))
        .args(["local", "--run-id", "full", "--matches", "40", "--max-steps", "120"])
        .args(["--checkpoint-every", "2", "--runs-dir"])
        .arg(runs)
        .args(extra)
        .env("RUST_LOG", "warn")
        .output()
        .unwrap()
}

#[test]
fn a_checkpoint_into_a_full_disk_stops_cleanly_and_the_run_resumes_once_there_is_room() {
    let dir = scratch("full-disk");
    let Some(disk) = Tmpfs::mount(&dir, "3M") else {
        eprintln!("SKIPPED: cannot mount a tmpfs here (needs root)");
        return;
    };
    let runs = disk.mount_point.join("runs");
    let first = learner(&runs, &[]);
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert!(!first.status.success(), "the run fit in 3 MB: {stderr}");
    assert!(stderr.contains("No space left on device"), "{stderr}");
    let checkpoints = runs.join("full").join("checkpoints");
    let names: Vec<String> = std::fs::read_dir(&checkpoints)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| n.starts_with("match-")), "a half-written checkpoint: {names:?}");
    let written = names.len();
    assert!(written >= 1, "no checkpoint fitted at all: {names:?}");
    for name in &names {
        let sweep = Command::new(binary("tennis-evaluator"))
            .args(["sweep", "--matches", "2", "--skills", "0.5", "--checkpoint"])
            .arg(checkpoints.join(name))
            .output()
            .unwrap();
        assert!(sweep.status.success(), "{name}: {}", String::from_utf8_lossy(&sweep.stderr));
    }
    disk.resize("256M");
    let resumed = learner(&runs, &["--resume"]);
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    let log = std::fs::read_to_string(runs.join("full").join("train.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 40);
    eprintln!("checkpoints that fitted before the disk was full: {written}");
    drop(disk);
    let _ = std::fs::remove_dir_all(&dir);
}
