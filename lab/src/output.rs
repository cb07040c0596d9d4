//! Output files, each written completely or not at all (encoded in memory, written to a
//! temporary name in the same folder, then renamed over the final name), and output sets,
//! finished by a report that lists every file with its checksum ([`OutputSet`]).

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use image::{ImageFormat, Rgb};

use vkao::error::{Error, Result};

use crate::interrupt;

fn output_error(path: &Path, message: impl ToString) -> Error {
    Error::Output {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// How many names [`write_atomic`] tries before it gives up on a folder.
const TEMPORARY_ATTEMPTS: u32 = 1000;

/// Numbers the temporaries of this process.
static TEMPORARY_COUNTER: AtomicU32 = AtomicU32::new(0);

/// The temporary name of the `n`-th try for final name `name` in process `pid`:
/// `.NAME.vkao-PID-N.tmp`. The `vkao-` marks it as ours: the litter cleaner removes no
/// name without it (a user's `.notes.12-1.tmp` is not litter).
fn temporary_name(name: &str, pid: u32, n: u32) -> String {
    format!(".{name}.vkao-{pid}-{n}.tmp")
}

/// Whether a name is that of a folder vkao makes: an [`OutputSet`]'s staging folder or a
/// [`probe_folder`] probe.
fn is_own_folder(file_name: &str) -> bool {
    [STAGING, PROBE]
        .iter()
        .any(|kind| file_name.starts_with(&format!(".{kind}.")))
}

/// The name of a [`probe_folder`] probe ([`temporary_name`]'s form).
const PROBE: &str = "probe";

/// Whether entries can be made in the folder `dir`, by making one (a folder of
/// [`temporary_name`]'s form, removed at once): what the system's permission bits say is
/// not enough (root on /proc, a read-only mount, a full quota).
pub fn probe_folder(dir: &Path) -> std::io::Result<()> {
    // A name already taken (a killed run's probe, a planted entry) is skipped, not taken
    // for a folder that cannot be written.
    for _ in 0..TEMPORARY_ATTEMPTS {
        let n = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
        let probe = dir.join(temporary_name(PROBE, std::process::id(), n));
        match interrupt::create_tracked(&probe, |p| std::fs::create_dir(p)) {
            Ok(()) => {
                let removed = std::fs::remove_dir(&probe);
                interrupt::untrack(&probe);
                return removed;
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other(format!(
        "{TEMPORARY_ATTEMPTS} probe names in it are taken"
    )))
}

/// The process that made a temporary of [`temporary_name`]'s form.
fn temporary_owner(file_name: &str) -> Option<u32> {
    let stem = file_name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (_, tail) = stem.rsplit_once('.')?;
    let (pid, n) = tail.strip_prefix("vkao-")?.split_once('-')?;
    n.parse::<u32>().ok()?;
    pid.parse().ok()
}

/// Writes `bytes` to `path` atomically: into a new temporary file in the same folder, then
/// renamed over `path`.
///
/// The temporary is created exclusively (`O_CREAT | O_EXCL`): whatever already has its name,
/// a symbolic link planted there included, is never opened or followed; the next name is
/// tried instead. On any failure the temporary is removed, and a signal that ends the
/// process removes it too ([`crate::interrupt`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| output_error(path, "not a file path"))?;
    let pid = std::process::id();
    let mut attempts = 0;
    let (temporary, mut file) = loop {
        let n = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
        let temporary: PathBuf = path.with_file_name(temporary_name(name, pid, n));
        let created = interrupt::create_tracked(&temporary, |path| {
            std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(path)
        });
        match created {
            Ok(file) => break (temporary, file),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                attempts += 1;
                if attempts >= TEMPORARY_ATTEMPTS {
                    return Err(output_error(
                        path,
                        format!("{attempts} temporary names beside it are taken"),
                    ));
                }
            }
            Err(e) => return Err(output_error(path, e)),
        }
    };
    let written = file
        .write_all(bytes)
        .and_then(|()| file.flush())
        .and_then(|()| {
            drop(file);
            std::fs::rename(&temporary, path)
        })
        .map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            output_error(path, e)
        });
    interrupt::untrack(&temporary);
    written
}

/// Removes the temporaries that earlier vkao runs left in `dir` when they were killed:
/// files named as [`write_atomic`] names them, and [`OutputSet`] staging folders, whose
/// process no longer runs. Only checked
/// where running processes are listed in `/proc` (Linux); elsewhere nothing is removed.
/// Returns how many were removed.
pub fn remove_litter(dir: &Path) -> usize {
    let proc_listed = Path::new("/proc/self").exists();
    if !proc_listed {
        return 0;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temporary_owner) else {
            continue;
        };
        let alive = Path::new(&format!("/proc/{pid}")).exists();
        if alive {
            continue;
        }
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        // A folder only when it has the name of one vkao makes.
        let gone = if is_dir {
            is_own_folder(&name.to_string_lossy()) && std::fs::remove_dir_all(entry.path()).is_ok()
        } else {
            std::fs::remove_file(entry.path()).is_ok()
        };
        removed += usize::from(gone);
    }
    removed
}

/// One file of an output set, as its manifest lists it.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct OutputFile {
    /// The file's name in the output folder.
    pub file: String,
    /// Its size in bytes.
    pub bytes: u64,
    /// Its 64-bit FNV-1a checksum ([`vkao::vk::checksum`]), 16 lowercase hex digits.
    pub fnv1a64: String,
}

/// The files one run writes into its output folder, finished by a manifest (the run's
/// report) written last that lists every other file with its size and checksum.
///
/// [`OutputSet::begin`] takes the folder's lock (another vkao run writing there waits, up to
/// a minute), removes what ended runs left (temporaries, staging folders), and opens a
/// staging folder inside the output folder (`.staging.vkao-PID-N.tmp`) that every file of
/// the set is written into. Only [`OutputSet::finish`], once every file is written, moves
/// them into place: the old manifest is removed, the new files renamed over the old, the
/// names the run owns that this set did not write removed, and the manifest moved in last.
/// So a run that fails or is killed before then leaves the previous set whole (a killed
/// run's staging folder is removed by the next run, and one ended by a signal that stops
/// runs, SIGINT, SIGTERM and the like, removes its own: [`crate::interrupt`]), and a file
/// in the folder that vkao does not own is never touched. A signal during the moves waits
/// until they are done.
#[derive(Debug)]
pub struct OutputSet {
    dir: PathBuf,
    staging: PathBuf,
    manifest: String,
    owned: Vec<String>,
    written: Vec<OutputFile>,
    /// Holds the folder's lock until the set is finished or dropped.
    _lock: Option<std::fs::File>,
}

/// The most bytes of one output file read back for its checksum.
const MAX_OUTPUT_BYTES: u64 = 1 << 36;

/// The name of a staging folder ([`temporary_name`]'s form, so that the litter cleaner
/// knows its process).
const STAGING: &str = "staging";

impl OutputSet {
    /// Starts a set in the existing folder `dir` whose manifest is `manifest`; `owned` are
    /// the other names such a run can write, removed when the set is finished if it did not
    /// write them.
    pub fn begin(dir: &Path, manifest: &str, owned: &[String]) -> Result<OutputSet> {
        let lock = lock_folder(dir)?;
        remove_litter(dir);
        let pid = std::process::id();
        let staging = loop {
            let n = TEMPORARY_COUNTER.fetch_add(1, Ordering::Relaxed);
            let staging = dir.join(temporary_name(STAGING, pid, n));
            match interrupt::create_tracked(&staging, |p| std::fs::create_dir(p)) {
                Ok(()) => break staging,
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(output_error(&staging, e)),
            }
        };
        Ok(OutputSet {
            dir: dir.to_path_buf(),
            staging,
            manifest: manifest.to_string(),
            owned: owned.to_vec(),
            written: Vec::new(),
            _lock: lock,
        })
    }

    /// The path `name` is written to until the set is finished (in the staging folder).
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// The files written so far, in order.
    pub fn files(&self) -> &[OutputFile] {
        &self.written
    }

    /// Writes the file `name` with `write` (given its path) and records its size and checksum
    /// as it is on disk.
    pub fn add(&mut self, name: &str, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        let path = self.path(name);
        write(&path)?;
        let bytes = crate::input::read_regular(&path, MAX_OUTPUT_BYTES)
            .map_err(|e| output_error(&path, format!("cannot read it back: {e}")))?;
        self.written.push(OutputFile {
            file: name.to_string(),
            bytes: bytes.len() as u64,
            fnv1a64: format!("{:016x}", vkao::vk::checksum::fnv1a64(&bytes)),
        });
        Ok(())
    }

    /// The bytes of the file `name` this set wrote (read back), if it wrote one.
    pub fn written(&self, name: &str) -> Option<Vec<u8>> {
        self.written.iter().find(|f| f.file == name)?;
        crate::input::read_regular(&self.path(name), MAX_OUTPUT_BYTES).ok()
    }

    /// Writes `bytes` as the file `name` (atomically) and records it.
    pub fn add_bytes(&mut self, name: &str, bytes: &[u8]) -> Result<()> {
        self.add(name, |path| write_atomic(path, bytes))
    }

    /// Writes the manifest, `report` (a JSON object) with `outputs` set to the files
    /// written, each with its size and checksum, then moves the set into the output folder,
    /// the manifest last (see [`OutputSet`]). Returns the manifest's path there.
    pub fn finish(self, report: &impl serde::Serialize) -> Result<PathBuf> {
        let target = self.dir.join(&self.manifest);
        let mut value = serde_json::to_value(report).map_err(|e| output_error(&target, e))?;
        let outputs = serde_json::to_value(&self.written).map_err(|e| output_error(&target, e))?;
        value
            .as_object_mut()
            .ok_or_else(|| output_error(&target, "the report is not a JSON object"))?
            .insert("outputs".to_string(), outputs);
        let text = serde_json::to_string_pretty(&value).map_err(|e| output_error(&target, e))?;
        write_atomic(&self.path(&self.manifest), text.as_bytes())?;
        // Whatever would stop a move is found before anything moves.
        let names: Vec<&str> = self.written.iter().map(|f| f.file.as_str()).collect();
        for name in names.iter().copied().chain([self.manifest.as_str()]) {
            let path = self.dir.join(name);
            if path.symlink_metadata().is_ok_and(|m| m.is_dir()) {
                return Err(output_error(&path, "a directory is in the way"));
            }
        }
        interrupt::without_interruption(|| self.move_into_place(&names, &target))?;
        Ok(target)
    }

    /// The moves of [`OutputSet::finish`], from the old report's removal to the new one's
    /// arrival.
    fn move_into_place(&self, names: &[&str], target: &Path) -> Result<()> {
        let remove = |path: &Path| match std::fs::remove_file(path) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(output_error(path, e)),
            _ => Ok(()),
        };
        remove(target)?;
        for name in names {
            let to = self.dir.join(name);
            std::fs::rename(self.path(name), &to).map_err(|e| output_error(&to, e))?;
        }
        for name in self.owned.iter().filter(|o| !names.contains(&o.as_str())) {
            let path = self.dir.join(name);
            // A directory of that name is not ours to remove.
            if path.symlink_metadata().is_ok_and(|m| !m.is_dir()) {
                remove(&path)?;
            }
        }
        std::fs::rename(self.path(&self.manifest), target).map_err(|e| output_error(target, e))
    }
}

impl Drop for OutputSet {
    /// Removes the staging folder: empty after a finished set, the unfinished files of a
    /// failed one.
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.staging);
        interrupt::untrack(&self.staging);
    }
}

/// How long [`OutputSet::begin`] waits for another run to finish writing the same folder.
const LOCK_WAIT: std::time::Duration = std::time::Duration::from_secs(60);

/// Takes an exclusive advisory lock on the folder itself (no lock file is left behind; the
/// system releases it when the process ends, killed or not). Waits up to [`LOCK_WAIT`].
#[cfg(unix)]
fn lock_folder(dir: &Path) -> Result<Option<std::fs::File>> {
    use std::os::fd::AsRawFd;
    let folder = std::fs::File::open(dir).map_err(|e| output_error(dir, e))?;
    let started = std::time::Instant::now();
    loop {
        // SAFETY: flock only reads the descriptor, which `folder` keeps open for the call.
        let locked = unsafe { libc::flock(folder.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
        if locked == 0 {
            return Ok(Some(folder));
        }
        let error = std::io::Error::last_os_error();
        if error.kind() != std::io::ErrorKind::WouldBlock {
            // A file system without locks: go on unlocked.
            return Ok(None);
        }
        if started.elapsed() > LOCK_WAIT {
            return Err(output_error(
                dir,
                format!(
                    "another vkao run has been writing into this folder for over {} s",
                    LOCK_WAIT.as_secs()
                ),
            ));
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

#[cfg(not(unix))]
fn lock_folder(_dir: &Path) -> Result<Option<std::fs::File>> {
    Ok(None)
}

fn check_size(path: &Path, width: u32, height: u32, len: usize) -> Result<()> {
    if width as usize * height as usize != len {
        return Err(output_error(
            path,
            format!("{len} values do not fill a {width}x{height} image"),
        ));
    }
    Ok(())
}

/// Encodes `image` as `format` and writes it to `path` atomically.
fn write_image(path: &Path, image: image::DynamicImage, format: ImageFormat) -> Result<()> {
    let mut bytes = Cursor::new(Vec::new());
    image
        .write_to(&mut bytes, format)
        .map_err(|e| output_error(path, e))?;
    write_atomic(path, bytes.get_ref())
}

/// A 32-bit float OpenEXR image whose R channel (and G and B, for viewers) holds `values`,
/// row 0 at the top.
pub fn write_exr(path: &Path, width: u32, height: u32, values: &[f32]) -> Result<()> {
    check_size(path, width, height, values.len())?;
    let image = image::ImageBuffer::from_fn(width, height, |x, y| {
        let v = values[(y * width + x) as usize];
        Rgb([v, v, v])
    });
    write_image(
        path,
        image::DynamicImage::ImageRgb32F(image),
        ImageFormat::OpenExr,
    )
}

/// An RGB float EXR of `vectors` (bent normals: x, y, z in the three channels), row 0 at
/// the top.
pub fn write_exr_rgb(path: &Path, width: u32, height: u32, vectors: &[[f32; 3]]) -> Result<()> {
    check_size(path, width, height, vectors.len())?;
    let image =
        image::ImageBuffer::from_fn(width, height, |x, y| Rgb(vectors[(y * width + x) as usize]));
    write_image(
        path,
        image::DynamicImage::ImageRgb32F(image),
        ImageFormat::OpenExr,
    )
}

/// An 8-bit RGB PNG of `rgb` (three bytes a pixel), row 0 at the top.
pub fn write_png_rgb(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    check_size(path, width, height, rgb.len() / 3)?;
    let image = image::RgbImage::from_raw(width, height, rgb.to_vec())
        .ok_or_else(|| output_error(path, "image buffer size mismatch"))?;
    write_image(
        path,
        image::DynamicImage::ImageRgb8(image),
        ImageFormat::Png,
    )
}

/// Unit vectors for eyes, as normal maps show them: each component c as round((c + 1) / 2 *
/// 255); a zero vector (background) is black.
pub fn vectors_for_eyes(vectors: &[[f32; 3]]) -> Vec<u8> {
    vectors
        .iter()
        .flat_map(|v| {
            let background = v.iter().all(|&c| c == 0.0);
            v.map(|c| match background {
                true => 0,
                false => ((c.clamp(-1.0, 1.0) + 1.0) * 0.5 * 255.0).round() as u8,
            })
        })
        .collect()
}

/// An 8-bit grayscale PNG of `values`, row 0 at the top.
pub fn write_png_gray(path: &Path, width: u32, height: u32, values: &[u8]) -> Result<()> {
    check_size(path, width, height, values.len())?;
    let image = image::GrayImage::from_raw(width, height, values.to_vec())
        .ok_or_else(|| output_error(path, "image buffer size mismatch"))?;
    write_image(
        path,
        image::DynamicImage::ImageLuma8(image),
        ImageFormat::Png,
    )
}

/// k_A as 8-bit gray, round(k_A * 255) per the conventions.
pub fn ao_for_eyes(ao: &[f32]) -> Vec<u8> {
    ao.iter()
        .map(|&k| (k.clamp(0.0, 1.0) * 255.0).round() as u8)
        .collect()
}

/// Linear depth for eyes: near geometry bright, far geometry dark, background black.
/// Uses the logarithm of depth so that near and far detail both show.
pub fn depth_for_eyes(depth: &[f32]) -> Vec<u8> {
    let seen = depth.iter().copied().filter(|&d| d > 0.0);
    let (lo, hi) = seen.fold((f32::INFINITY, 0.0f32), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    let (log_lo, log_hi) = (lo.ln(), hi.ln());
    let span = (log_hi - log_lo).max(f32::MIN_POSITIVE);
    depth
        .iter()
        .map(|&d| {
            if d > 0.0 {
                let t = ((d.ln() - log_lo) / span).clamp(0.0, 1.0);
                (255.0 - t * 215.0).round() as u8
            } else {
                0
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ao_for_eyes_rounds_and_clamps() {
        assert_eq!(
            ao_for_eyes(&[0.0, 1.0, 0.5, 0.999, -0.1, 1.5]),
            vec![0, 255, 128, 255, 0, 255]
        );
    }

    #[test]
    fn depth_for_eyes_maps_near_to_white_far_to_grey_background_to_black() {
        assert_eq!(
            depth_for_eyes(&[1.0, 100.0, 0.0, 10.0]),
            vec![255, 40, 0, 148]
        );
        assert_eq!(depth_for_eyes(&[0.0, 0.0]), vec![0, 0]);
        assert_eq!(depth_for_eyes(&[3.0]), vec![255]);
    }

    fn temp(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vkao-output-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_at_a_temporary_name_is_never_followed() {
        let dir = temp("symlink");
        let victim = dir.join("victim");
        std::fs::write(&victim, b"precious").unwrap();
        let pid = std::process::id();
        let next = TEMPORARY_COUNTER.load(Ordering::Relaxed);
        let planted: Vec<PathBuf> = (next..next + 20)
            .map(|n| dir.join(temporary_name("out.json", pid, n)))
            .collect();
        for link in &planted {
            std::os::unix::fs::symlink(&victim, link).unwrap();
        }
        write_atomic(&dir.join("out.json"), b"new").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert_eq!(std::fs::read(dir.join("out.json")).unwrap(), b"new");
        // The links are someone else's: left as they are; no temporary of ours is left.
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names.len(), 2 + planted.len(), "{names:?}");
        assert!(planted.iter().all(|l| l.is_symlink()));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporary_names_parse_back_to_their_process() {
        assert_eq!(
            temporary_owner(&temporary_name("ao-gtao.exr", 42, 7)),
            Some(42)
        );
        for other in [
            ".notes.tmp",
            ".notes.999999-1.tmp",
            ".ao-gtao.exr.42-7.tmp",
            "depth.exr",
            ".a.b-c.tmp",
            "x.1-2.tmp",
            ".a.1-2.tmpx",
        ] {
            assert_eq!(temporary_owner(other), None, "{other}");
        }
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn litter_of_ended_processes_is_removed_and_nothing_else() {
        let dir = temp("litter");
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let ended = child.id();
        child.wait().unwrap();
        let dead = dir.join(temporary_name("depth.exr", ended, 3));
        let ours = dir.join(temporary_name("depth.exr", std::process::id(), 9));
        let unrelated = dir.join(".notes.tmp");
        for path in [&dead, &ours, &unrelated] {
            std::fs::write(path, b"x").unwrap();
        }
        assert_eq!(remove_litter(&dir), 1);
        assert!(!dead.exists() && ours.exists() && unrelated.exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_set_replaces_the_old_one_only_once_whole_and_never_touches_other_files() {
        let dir = temp("set");
        for name in ["report.json", "a.png", "b.png", "mine.txt"] {
            std::fs::write(dir.join(name), b"old").unwrap();
        }
        std::fs::create_dir(dir.join("c.png")).unwrap();
        let owned = ["a.png", "b.png", "c.png"].map(String::from);
        let mut set = OutputSet::begin(&dir, "report.json", &owned).unwrap();
        set.add_bytes("a.png", b"foobar").unwrap();
        assert_eq!(set.written("a.png").unwrap(), b"foobar");
        // Until it is finished, the old set is all the folder shows (and the staging folder).
        let shown: Vec<String> = names(&dir)
            .into_iter()
            .filter(|n| !is_own_folder(n))
            .collect();
        assert_eq!(
            shown,
            ["a.png", "b.png", "c.png", "mine.txt", "report.json"]
        );
        assert_eq!(std::fs::read(dir.join("a.png")).unwrap(), b"old");
        set.finish(&serde_json::json!({"run": 1})).unwrap();
        // The new set, b.png (owned, not written) gone, the user's file and the directory kept.
        assert_eq!(names(&dir), ["a.png", "c.png", "mine.txt", "report.json"]);
        assert_eq!(std::fs::read(dir.join("a.png")).unwrap(), b"foobar");
        assert_eq!(std::fs::read(dir.join("mine.txt")).unwrap(), b"old");
        let report: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("report.json")).unwrap()).unwrap();
        assert_eq!(
            report,
            serde_json::json!({"run": 1, "outputs": [
                {"file": "a.png", "bytes": 6, "fnv1a64": "85944171f73967e8"}
            ]})
        );
        // A set that cannot be moved into place (a directory where c.png goes) fails before
        // anything moves: the set before it stays whole, and nothing of it is left.
        let mut set = OutputSet::begin(&dir, "report.json", &owned).unwrap();
        set.add_bytes("a.png", b"second").unwrap();
        set.add_bytes("c.png", b"x").unwrap();
        let error = set.finish(&serde_json::json!({"run": 2})).unwrap_err();
        assert!(
            error.to_string().contains("a directory is in the way"),
            "{error}"
        );
        assert_eq!(names(&dir), ["a.png", "c.png", "mine.txt", "report.json"]);
        assert_eq!(std::fs::read(dir.join("a.png")).unwrap(), b"foobar");
        // A set dropped unfinished (a failed run) leaves nothing either.
        let mut set = OutputSet::begin(&dir, "report.json", &owned).unwrap();
        set.add_bytes("b.png", b"half").unwrap();
        drop(set);
        assert_eq!(names(&dir), ["a.png", "c.png", "mine.txt", "report.json"]);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_staging_folder_of_a_killed_run_is_litter_and_a_users_folder_is_not() {
        let dir = temp("staging-litter");
        // No process has pid u32::MAX - 1.
        let dead = dir.join(temporary_name(STAGING, u32::MAX - 1, 0));
        std::fs::create_dir(&dead).unwrap();
        std::fs::write(dead.join("ao-gtao.png"), b"x").unwrap();
        let probe = dir.join(temporary_name(PROBE, u32::MAX - 1, 1));
        std::fs::create_dir(&probe).unwrap();
        let lookalike = dir.join(temporary_name("photos", u32::MAX - 1, 0));
        std::fs::create_dir(&lookalike).unwrap();
        assert_eq!(remove_litter(&dir), 2);
        assert!(!dead.exists() && !probe.exists() && lookalike.is_dir());
        // A probe leaves nothing behind, and skips a name already taken.
        let next = TEMPORARY_COUNTER.load(Ordering::Relaxed);
        let taken = dir.join(temporary_name(PROBE, std::process::id(), next));
        std::fs::create_dir(&taken).unwrap();
        probe_folder(&dir).unwrap();
        std::fs::remove_dir(&taken).unwrap();
        assert_eq!(
            names(&dir),
            [lookalike.file_name().unwrap().to_str().unwrap()]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_second_set_in_one_folder_waits_for_the_first() {
        let dir = temp("lock");
        let first = OutputSet::begin(&dir, "report.json", &[]).unwrap();
        let started = std::time::Instant::now();
        let second = {
            let dir = dir.clone();
            std::thread::spawn(move || {
                let set = OutputSet::begin(&dir, "report.json", &[]).unwrap();
                (started.elapsed(), set)
            })
        };
        std::thread::sleep(std::time::Duration::from_millis(400));
        drop(first);
        let (waited, _set) = second.join().unwrap();
        assert!(
            waited >= std::time::Duration::from_millis(400),
            "{waited:?}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn exr_round_trips_and_failed_writes_leave_nothing() {
        let dir = std::env::temp_dir().join(format!("vkao-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.exr");
        let values = [0.0, 0.25, 1.5, 1e6, 3.0, 7.0];
        write_exr(&path, 3, 2, &values).unwrap();
        let back = image::open(&path).unwrap().to_rgb32f();
        assert_eq!((back.width(), back.height()), (3, 2));
        let red: Vec<f32> = back.pixels().map(|p| p.0[0]).collect();
        assert_eq!(red, values);
        assert!(write_exr(&dir.join("bad.exr"), 4, 2, &values).is_err());
        assert!(!dir.join("bad.exr").exists());
        let missing = dir.join("no/such/dir/x.png");
        assert!(write_png_gray(&missing, 1, 1, &[0]).is_err());
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
