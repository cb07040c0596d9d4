//! Reading the files vkao is given (scenes) or keeps (the reference cache): only regular
//! files, never more than a stated number of bytes.
//!
//! A FIFO, a terminal, a socket or a device file at a path could block the reader forever
//! (a FIFO without a writer, a terminal) or feed it without end (`/dev/zero`). So a file is
//! opened without blocking, its kind is checked on the open handle (no window between a check
//! and the open), and reading stops one byte after the limit.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Why a file could not be read, in words fit for an error line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ReadError {
    /// Nothing at the path.
    NotFound,
    /// Something other than a regular file (named: `a directory`, `a FIFO`, ...).
    NotRegular(&'static str),
    /// More bytes than the limit.
    TooLarge {
        /// The limit, in bytes.
        limit: u64,
    },
    /// Opening or reading failed otherwise (the system's message).
    Io(String),
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::NotFound => write!(f, "no such file"),
            ReadError::NotRegular(kind) => write!(f, "{kind}, not a regular file"),
            ReadError::TooLarge { limit } => write!(f, "larger than the limit of {limit} bytes"),
            ReadError::Io(message) => write!(f, "{message}"),
        }
    }
}

/// The kind of a file that is not a regular one, in words.
fn kind_of(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_socket() {
            return "a socket";
        }
    }
    if file_type.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

pub(crate) fn io_error(error: std::io::Error) -> ReadError {
    match error.kind() {
        std::io::ErrorKind::NotFound => ReadError::NotFound,
        _ => ReadError::Io(error.to_string()),
    }
}

/// Opens `path` for reading without blocking on a FIFO or device (symbolic links are
/// followed: a link to a regular file is read).
fn open_nonblocking(path: &Path) -> std::io::Result<File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // O_NONBLOCK: open() of a FIFO without a writer returns at once; it changes nothing
        // for regular files. O_NOCTTY: a terminal never becomes the controlling one.
        options.custom_flags(libc::O_NONBLOCK | libc::O_NOCTTY);
    }
    options.open(path)
}

/// Reads the regular file at `path`, refusing anything else and any file over `limit` bytes.
pub fn read_regular(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    // Where opening is not checked by the open handle (non-Unix), look first.
    #[cfg(not(unix))]
    {
        let metadata = std::fs::metadata(path).map_err(io_error)?;
        if !metadata.is_file() {
            return Err(ReadError::NotRegular(kind_of(metadata.file_type())));
        }
    }
    let file = open_nonblocking(path).map_err(io_error)?;
    let metadata = file.metadata().map_err(io_error)?;
    if !metadata.is_file() {
        return Err(ReadError::NotRegular(kind_of(metadata.file_type())));
    }
    if metadata.len() > limit {
        return Err(ReadError::TooLarge { limit });
    }
    let mut bytes = Vec::with_capacity(metadata.len() as usize);
    // The file may grow after the check: never read more than one byte past the limit.
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(io_error)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(tag: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("vkao-input-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn regular_files_are_read_within_the_limit() {
        let dir = temp("regular");
        let path = dir.join("f");
        std::fs::write(&path, b"12345").unwrap();
        assert_eq!(read_regular(&path, 5).unwrap(), b"12345");
        assert_eq!(
            read_regular(&path, 4),
            Err(ReadError::TooLarge { limit: 4 })
        );
        assert_eq!(read_regular(&dir.join("none"), 5), Err(ReadError::NotFound));
        assert_eq!(
            read_regular(&dir, 5),
            Err(ReadError::NotRegular("a directory"))
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn devices_and_fifos_are_refused_at_once() {
        assert_eq!(
            read_regular(Path::new("/dev/zero"), 1 << 20),
            Err(ReadError::NotRegular("a character device"))
        );
        let dir = temp("fifo");
        let fifo = dir.join("fifo");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        // Without O_NONBLOCK this open would wait for a writer forever.
        assert_eq!(
            read_regular(&fifo, 10),
            Err(ReadError::NotRegular("a FIFO"))
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
