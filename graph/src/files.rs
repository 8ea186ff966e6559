//! Files nodes read and write. Graph files are shared like documents, so every path in one is
//! untrusted: reads stay in the graph's folder, writes in the output folder, only regular files
//! are opened, and writes are atomic, never through a link, and never over the graph file or a
//! file a node reads.

use std::collections::BTreeSet;
use std::ffi::OsStr;
use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

/// Where nodes may read and write files. Graph files are shared between people, so a path in a
/// graph is confined to the graph's folder (reads) and the output folder (writes) unless the user
/// allowed it explicitly (on the command line).
#[derive(Clone, Debug)]
pub struct FilePolicy {
    /// The graph file's folder: relative input paths resolve here.
    pub graph_dir: PathBuf,
    /// Where outputs go (`--out`, else the graph's folder).
    pub out_dir: PathBuf,
    /// Extra paths (files or folders) the user allowed outside those two.
    pub allowed: Vec<PathBuf>,
    /// The largest file a node may read, bytes.
    pub max_read_bytes: u64,
    /// Files no node may write: the graph file, and every file a node of an evaluated graph
    /// reads (the evaluator adds those). Shared by the clones of one session.
    protected: Arc<Mutex<BTreeSet<PathBuf>>>,
}

impl FilePolicy {
    pub fn new(graph_dir: impl Into<PathBuf>) -> FilePolicy {
        let graph_dir = graph_dir.into();
        FilePolicy {
            out_dir: graph_dir.clone(),
            graph_dir,
            allowed: vec![],
            max_read_bytes: 512 << 20,
            protected: Default::default(),
        }
    }

    fn allowed_by_user(&self, path: &Path) -> bool {
        self.allowed.iter().any(|a| path.starts_with(normalize(a)))
    }

    /// Refuses writes to `path` from now on (the graph file, a node's input file).
    pub fn protect(&self, path: &Path) {
        let full = normalize(&self.graph_dir.join(path));
        let mut set = self.protected.lock().unwrap_or_else(|e| e.into_inner());
        if set.contains(&full) {
            return;
        }
        if let Ok(real) = full.canonicalize() {
            set.insert(real);
        }
        set.insert(full);
    }

    /// Protects the file a node reads at `rel` (relative to the graph's folder), if it resolves.
    pub(crate) fn protect_read(&self, rel: &str) {
        if let Ok(full) = self.resolve_read(rel) {
            self.protect(&full);
        }
    }

    fn is_protected(&self, full: &Path) -> bool {
        let set = self.protected.lock().unwrap_or_else(|e| e.into_inner());
        set.contains(full) || full.canonicalize().is_ok_and(|real| set.contains(&real))
    }

    /// Size and modification time of a file a node reads (zeros when it cannot be resolved or
    /// read: the node then fails with the reason when it runs), for the cache key.
    pub fn stamp(&self, path: &str) -> [u8; 24] {
        let mut out = [0u8; 24];
        let meta = self
            .resolve_read(path)
            .ok()
            .and_then(|p| std::fs::metadata(p).ok());
        if let Some(m) = meta {
            out[..8].copy_from_slice(&m.len().to_le_bytes());
            let modified = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            out[8..].copy_from_slice(&modified.to_le_bytes()[..16]);
        }
        out
    }

    /// Resolves a path read by a node; refuses one that leaves the graph's folder.
    pub fn resolve_read(&self, path: &str) -> Result<PathBuf, String> {
        let full = normalize(&self.graph_dir.join(path));
        let inside = full.starts_with(normalize(&self.graph_dir));
        if !(inside || self.allowed_by_user(&full)) {
            return Err(format!(
                "`{path}` is outside the graph's folder `{}`; move the file next to the graph, \
                 or allow it on the command line (--allow-path)",
                self.graph_dir.display()
            ));
        }
        // Symlinks could still lead out; compare the real paths when the file exists.
        if let (Ok(real), Ok(base)) = (full.canonicalize(), self.graph_dir.canonicalize()) {
            if !real.starts_with(&base)
                && !self.allowed_by_user(&real)
                && !self.allowed_by_user(&full)
            {
                return Err(format!(
                    "`{path}` is a link to `{}`, outside the graph's folder",
                    real.display()
                ));
            }
        }
        Ok(full)
    }

    /// Resolves a path written by a node; refuses one that leaves the output folder, names a
    /// hidden file or folder (`.git/config`, a temporary file), or is a protected file.
    pub fn resolve_write(&self, path: &str) -> Result<PathBuf, String> {
        let full = normalize(&self.out_dir.join(path));
        if self.is_protected(&full) {
            return Err(format!(
                "`{path}` is the graph file or a file a node reads; write to another name"
            ));
        }
        if self.allowed_by_user(&full) {
            return Ok(full);
        }
        let outside = || {
            format!(
                "`{path}` is outside the output folder `{}`; use a relative path, or allow it on \
                 the command line (--allow-path)",
                self.out_dir.display()
            )
        };
        let base = normalize(&self.out_dir);
        let Ok(inner) = full.strip_prefix(&base) else {
            return Err(outside());
        };
        if inner
            .components()
            .any(|c| c.as_os_str().to_string_lossy().starts_with('.'))
        {
            return Err(format!(
                "`{path}` names a hidden file or folder; outputs have visible names"
            ));
        }
        // A symbolic link inside the output folder could still lead out: compare the real path of
        // the deepest part that exists.
        let existing = full.ancestors().find(|a| a.exists());
        if let (Some(existing), Ok(base)) = (existing, self.out_dir.canonicalize()) {
            let real = existing
                .canonicalize()
                .map_err(|e| format!("`{path}`: {e}"))?;
            if !real.starts_with(&base) && !self.allowed_by_user(&real) {
                return Err(format!(
                    "`{path}` goes through a link to `{}`, outside the output folder",
                    real.display()
                ));
            }
        }
        Ok(full)
    }
}

/// Lexical normalisation: resolves `.` and `..` without touching the file system.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir => {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// Whether `path` ends in one of `extensions` (case-insensitive; any when empty).
pub fn has_extension(path: &str, extensions: &[&str]) -> bool {
    let lower = path.to_ascii_lowercase();
    extensions.is_empty() || extensions.iter().any(|e| lower.ends_with(&format!(".{e}")))
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

/// Reads a whole file, at most `limit` bytes. Only a regular file is read: a FIFO or a device
/// would block or never end. It is opened without blocking and checked after opening, so it
/// cannot be swapped for a FIFO in between.
pub fn read_regular(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(invalid(format!(
            "`{}` is not a regular file (a folder, FIFO or device); give a file",
            path.display()
        )));
    }
    if meta.len() > limit {
        return Err(invalid(format!(
            "`{}` is {} bytes; the limit is {limit}",
            path.display(),
            meta.len()
        )));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(invalid(format!(
            "`{}` grew past the limit of {limit} bytes while being read",
            path.display()
        )));
    }
    Ok(bytes)
}

/// Writes a file atomically: a temporary file in the same folder, created exclusively (a file or
/// link already at its name is never opened), flushed, then renamed over the target. A failure at
/// any point leaves the old file as it was. The target keeps its permissions; a target that is a
/// symbolic link is refused (writing through it could land anywhere). Temporary files left by
/// interrupted writes of the same name are removed first.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| invalid(format!("`{}` names no file", path.display())))?;
    std::fs::create_dir_all(dir)?;
    let mode = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            let target = std::fs::read_link(path).unwrap_or_default();
            return Err(invalid(format!(
                "`{}` is a symbolic link (to `{}`); Heliform writes no file through a link: \
                 give the target's path",
                path.display(),
                target.display()
            )));
        }
        Ok(m) if !m.is_file() => {
            return Err(invalid(format!(
                "`{}` exists and is not a regular file",
                path.display()
            )))
        }
        Ok(m) => Some(m.permissions()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => None,
        Err(e) => return Err(e),
    };
    remove_stale_temporaries(dir, name);
    let (tmp, mut file) = create_temporary(dir, name)?;
    let result = (|| {
        if let Some(mode) = mode {
            file.set_permissions(mode)?;
        }
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&tmp, path)?;
        // The rename is durable once the folder is flushed (not possible everywhere: best effort).
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Opens an existing regular file to append to, never through a link (`O_NOFOLLOW`): for a log
/// that grows one record at a time, created (atomically) by [`write_atomic`] first.
pub fn append_regular(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.append(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW);
    }
    let file = options.open(path)?;
    if !file.metadata()?.is_file() {
        return Err(invalid(format!(
            "`{}` is not a regular file",
            path.display()
        )));
    }
    Ok(file)
}

fn temporary_prefix(name: &OsStr) -> String {
    format!(".{}.tmp-", name.to_string_lossy())
}

/// A new temporary file `.NAME.tmp-PID-N` in `dir`, created with `O_EXCL` (and `O_NOFOLLOW`):
/// a file or link planted at that name makes it try the next name instead of opening it.
fn create_temporary(dir: &Path, name: &OsStr) -> io::Result<(PathBuf, File)> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos() as u64);
    let prefix = temporary_prefix(name);
    let mut last = None;
    for _ in 0..64 {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed).wrapping_mul(7919) ^ nanos;
        let tmp = dir.join(format!("{prefix}{}-{n:x}", std::process::id()));
        let mut options = OpenOptions::new();
        options.write(true).create_new(true);
        #[cfg(unix)]
        {
            use std::os::unix::fs::OpenOptionsExt;
            options.custom_flags(libc::O_NOFOLLOW);
        }
        match options.open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no free temporary name")))
}

/// Removes `.NAME.tmp-PID...` files whose writing process is gone (an interrupted write of the
/// same name). A live process's temporary file is left to it.
fn remove_stale_temporaries(dir: &Path, name: &OsStr) {
    let prefix = temporary_prefix(name);
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name.to_str().and_then(|n| n.strip_prefix(&prefix)) else {
            continue;
        };
        let pid = rest.split('-').next().and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(|pid| !process_alive(pid)) {
            // Removes a link itself, never its target.
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(unix)]
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // Signal 0 checks that the process exists without signalling it; EPERM means it exists.
    // SAFETY: kill with signal 0 sends nothing and has no memory effects.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(not(unix))]
fn process_alive(_pid: u32) -> bool {
    // No cheap check: keep every temporary file rather than remove a live writer's.
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("heliform-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[cfg(unix)]
    #[test]
    fn a_link_planted_at_the_temporary_name_is_never_followed() {
        let dir = scratch("planted");
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, "keep").unwrap();
        // The names an earlier version used: `.NAME.tmp-PID`, for this process and the next ones.
        let me = std::process::id();
        for pid in [me, me + 1, me + 2] {
            std::os::unix::fs::symlink(&victim, dir.join(format!(".out.obj.tmp-{pid}"))).unwrap();
        }
        for n in 0..64 {
            let _ =
                std::os::unix::fs::symlink(&victim, dir.join(format!(".out.obj.tmp-{me}-{n:x}")));
        }
        write_atomic(&dir.join("out.obj"), b"mesh").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        assert_eq!(
            std::fs::read_to_string(dir.join("out.obj")).unwrap(),
            "mesh"
        );
    }

    #[cfg(unix)]
    #[test]
    fn the_target_keeps_its_mode_and_a_link_target_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = scratch("mode");
        let f = dir.join("g.json");
        std::fs::write(&f, "old").unwrap();
        std::fs::set_permissions(&f, std::fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&f, b"new").unwrap();
        let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600);
        let link = dir.join("link.json");
        std::os::unix::fs::symlink(&f, &link).unwrap();
        let e = write_atomic(&link, b"through").unwrap_err();
        assert!(e.to_string().contains("symbolic link"), "{e}");
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "new");
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
    }

    #[test]
    fn temporaries_of_dead_writers_are_removed_on_the_next_write() {
        let dir = scratch("stale");
        // A pid above the kernel's maximum (4194304 on Linux) belongs to no process.
        let stale = dir.join(".out.csv.tmp-4194999");
        let stale_new = dir.join(".out.csv.tmp-4194999-1f");
        let other = dir.join(".other.csv.tmp-4194999");
        for p in [&stale, &stale_new, &other] {
            std::fs::write(p, vec![0u8; 1024]).unwrap();
        }
        write_atomic(&dir.join("out.csv"), b"a,b\n").unwrap();
        assert!(!stale.exists() && !stale_new.exists());
        assert!(other.exists(), "a temporary of another name is left alone");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(".out.csv"))
            .collect();
        assert!(left.is_empty(), "{left:?}");
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let dir = scratch("fifo");
        let fifo = dir.join("weather.epw");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
        let e = read_regular(&fifo, 1 << 20).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let e = read_regular(&dir, 1 << 20).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
    }

    #[test]
    fn writes_refuse_hidden_names_and_protected_files() {
        let dir = scratch("policy");
        let policy = FilePolicy::new(&dir);
        assert!(policy.resolve_write(".git/config").is_err());
        assert!(policy.resolve_write("out/.hidden.csv").is_err());
        assert!(policy.resolve_write("out/table.csv").is_ok());
        std::fs::write(dir.join("shell.obj"), "v 0 0 0\n").unwrap();
        policy.protect_read("shell.obj");
        policy.protect(&dir.join("graph.json"));
        let e = policy.resolve_write("./shell.obj").unwrap_err();
        assert!(e.contains("a file a node reads"), "{e}");
        assert!(policy.resolve_write("graph.json").is_err());
    }
}
