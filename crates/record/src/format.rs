//! [`Format`]: the container of a recording, chosen by the output's extension.

use std::path::Path;

use crate::RecordError;

/// The container chosen by the output file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Animated GIF (256 colours, lossless in time, small).
    Gif,
    /// Animated PNG (lossless colours, larger).
    Apng,
    /// H.264 in MP4 through `ffmpeg` (smallest for long recordings).
    Mp4,
}

impl Format {
    /// The format for `path`'s extension (case-insensitive): `.gif`, `.png`
    /// or `.apng`, `.mp4`; any other is [`RecordError::UnknownExtension`].
    pub fn from_path(path: &Path) -> Result<Self, RecordError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("gif") => Ok(Self::Gif),
            Some("png" | "apng") => Ok(Self::Apng),
            Some("mp4") => Ok(Self::Mp4),
            Some(other) => Err(RecordError::UnknownExtension {
                path: path.to_path_buf(),
                ext: other.to_string(),
            }),
            None => Err(RecordError::NoExtension(path.to_path_buf())),
        }
    }

    /// A short name for messages: `GIF`, `APNG`, `MP4 (H.264)`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Gif => "GIF",
            Self::Apng => "APNG",
            Self::Mp4 => "MP4 (H.264)",
        }
    }

    /// A lower-case identifier: `gif`, `apng`, `mp4`.
    pub fn id(self) -> &'static str {
        match self {
            Self::Gif => "gif",
            Self::Apng => "apng",
            Self::Mp4 => "mp4",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::from_path(Path::new("a.gif")).unwrap(), Format::Gif);
        assert_eq!(Format::from_path(Path::new("a.GIF")).unwrap(), Format::Gif);
        assert_eq!(
            Format::from_path(Path::new("dir/a.png")).unwrap(),
            Format::Apng
        );
        assert_eq!(Format::from_path(Path::new("a.mp4")).unwrap(), Format::Mp4);
        let e = Format::from_path(Path::new("a.avi"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(".avi") && e.contains(".gif"), "{e}");
        assert!(matches!(
            Format::from_path(Path::new("a")),
            Err(RecordError::NoExtension(_))
        ));
    }
}
