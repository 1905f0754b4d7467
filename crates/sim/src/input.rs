//! [`read_bounded`]: the one way a file from outside is read (scenarios,
//! logged runs, the app's settings and last scenario). It refuses what is
//! not a regular file (a FIFO would block, `/dev/zero` never ends) before
//! opening it, symlinks followed, and reads at most `limit + 1` bytes
//! whatever size the file claims, so a file that grows or lies about its
//! size cannot exhaust memory.

use std::io::Read;
use std::path::Path;

/// Why a file could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Not a regular file (a folder, FIFO, socket or device).
    #[error("not a regular file ({0}); give a file")]
    NotAFile(&'static str),
    /// Longer than allowed.
    #[error("more than {limit} bytes: at most {limit} bytes are read from this kind of file")]
    TooLarge {
        /// The limit (bytes).
        limit: u64,
    },
    /// Not UTF-8 text.
    #[error("not UTF-8 text")]
    NotText,
    /// The system's error.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// What kind of thing `meta` is, for the message.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    let t = meta.file_type();
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() { "a folder" } else { "not a file" }
}

/// The bytes of `path`, at most `limit` of them (see the module).
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    // `metadata` follows symlinks, and does not open (a FIFO would block).
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile(kind(&meta)));
    }
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::with_capacity(meta.len().min(limit) as usize + 1);
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit });
    }
    Ok(bytes)
}

/// A reader of at most `limit` bytes: one more is an error
/// ([`std::io::ErrorKind::FileTooLarge`]), not a silent end.
pub struct Bounded<R> {
    inner: std::io::Take<R>,
    limit: u64,
    read: u64,
}

impl<R: Read> Read for Bounded<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(std::io::Error::new(
                std::io::ErrorKind::FileTooLarge,
                format!(
                    "more than {} bytes: at most {} bytes are read from this kind of file",
                    self.limit, self.limit
                ),
            ));
        }
        Ok(n)
    }
}

/// Opens `path` for streaming, refused as [`read_bounded`] refuses, and
/// reading at most `limit` bytes.
pub fn open_bounded(path: &Path, limit: u64) -> Result<Bounded<std::fs::File>, ReadError> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile(kind(&meta)));
    }
    let file = std::fs::File::open(path)?;
    Ok(Bounded {
        inner: file.take(limit.saturating_add(1)),
        limit,
        read: 0,
    })
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String, ReadError> {
    String::from_utf8(read_bounded(path, limit)?).map_err(|_| ReadError::NotText)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_folders_and_long_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("f.toml");
        std::fs::write(&f, "abcdefgh").unwrap();
        assert_eq!(read_text_bounded(&f, 8).unwrap(), "abcdefgh");
        assert!(matches!(
            read_bounded(&f, 7),
            Err(ReadError::TooLarge { limit: 7 })
        ));
        assert!(matches!(
            read_bounded(dir.path(), 9),
            Err(ReadError::NotAFile(_))
        ));
        #[cfg(unix)]
        {
            let link = dir.path().join("urandom.toml");
            std::os::unix::fs::symlink("/dev/urandom", &link).unwrap();
            let e = read_bounded(&link, 1 << 20).unwrap_err();
            assert!(e.to_string().contains("character device"), "{e}");
            let fifo = dir.path().join("pipe.toml");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|s| s.success()) {
                // Refused before opening: opening a FIFO would block.
                assert!(matches!(
                    read_bounded(&fifo, 9),
                    Err(ReadError::NotAFile("a FIFO"))
                ));
            }
        }
        let mut streamed = Vec::new();
        let e = open_bounded(&f, 5)
            .unwrap()
            .read_to_end(&mut streamed)
            .unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::FileTooLarge);
        std::fs::write(&f, [0xff, 0xfe]).unwrap();
        assert!(matches!(read_text_bounded(&f, 9), Err(ReadError::NotText)));
    }
}
