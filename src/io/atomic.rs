//! Output files written under a temporary name and renamed at the end, so a
//! failed or interrupted run never leaves a partial file under the final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file being written; becomes visible under its final name on [`commit`].
/// Dropped without commit, it removes its temporary file.
///
/// [`commit`]: AtomicFile::commit
pub struct AtomicFile {
    tmp: PathBuf,
    dest: PathBuf,
    out: Option<BufWriter<File>>,
}

/// The temporary name beside `dest`: `.NAME.tmp-PID`.
pub fn temp_name(dest: &Path) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dest.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

impl AtomicFile {
    pub fn create(dest: &Path) -> std::io::Result<Self> {
        let tmp = temp_name(dest);
        let file = crate::io::temp::create_registered(&tmp)?;
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            out: Some(BufWriter::new(file)),
        })
    }

    /// Flushes, syncs and renames onto the final name.
    pub fn commit(self) -> std::io::Result<()> {
        let dest = self.dest.clone();
        self.commit_to(&dest)
    }

    /// Like [`AtomicFile::commit`], under another name (a partial result).
    pub fn commit_to(mut self, dest: &Path) -> std::io::Result<()> {
        if let Some(out) = self.out.take() {
            let file = out.into_inner().map_err(|e| e.into_error())?;
            file.sync_all()?;
        }
        std::fs::rename(&self.tmp, dest)?;
        crate::io::temp::unregister_temp(&self.tmp);
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.out {
            Some(o) => o.write(buf),
            None => Err(std::io::Error::other("file already committed")),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.out {
            Some(o) => o.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.out.is_some() {
            self.out = None;
            let _ = std::fs::remove_file(&self.tmp);
            crate::io::temp::unregister_temp(&self.tmp);
        }
    }
}
