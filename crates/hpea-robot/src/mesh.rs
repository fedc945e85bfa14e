//! Where a URDF's mesh files are: `package://PKG/PATH`, `file://PATH`, relative or absolute
//! filenames, resolved against the URDF's directory and the package paths (`--package-path`
//! and `ROS_PACKAGE_PATH`, given by the caller: this crate reads no environment).

use std::path::{Path, PathBuf};

/// Resolves mesh filenames. Looking a file up is this module's only I/O (a `stat`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshLocator {
    /// Directory of the URDF: relative filenames are relative to it.
    pub urdf_dir: PathBuf,
    /// Package search paths, in order: for `package://PKG/PATH`, each `DIR/PKG/PATH`, and
    /// `DIR/PATH` when `DIR` itself is named `PKG`.
    pub package_paths: Vec<PathBuf>,
}

impl MeshLocator {
    /// A locator for a URDF in `urdf_dir` with these package paths.
    pub fn new(urdf_dir: impl Into<PathBuf>, package_paths: Vec<PathBuf>) -> Self {
        MeshLocator {
            urdf_dir: urdf_dir.into(),
            package_paths,
        }
    }

    /// The candidate paths for `filename`, in the order they are tried.
    pub fn candidates(&self, filename: &str) -> Vec<PathBuf> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (pkg, path) = rest.split_once('/').unwrap_or((rest, ""));
            let mut out = Vec::new();
            for dir in &self.package_paths {
                out.push(dir.join(pkg).join(path));
                if dir.file_name().is_some_and(|n| n == pkg) {
                    out.push(dir.join(path));
                }
            }
            out
        } else {
            let plain = filename.strip_prefix("file://").unwrap_or(filename);
            let p = Path::new(plain);
            if p.is_absolute() {
                vec![p.to_path_buf()]
            } else {
                vec![self.urdf_dir.join(p)]
            }
        }
    }

    /// The first candidate that is a file.
    pub fn resolve(&self, filename: &str) -> Option<PathBuf> {
        self.candidates(filename).into_iter().find(|p| p.is_file())
    }

    /// The candidates as one line, for an error message.
    pub fn searched(&self, filename: &str) -> String {
        let c = self.candidates(filename);
        if c.is_empty() {
            "no package path given (--package-path DIR or ROS_PACKAGE_PATH)".to_string()
        } else {
            c.iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        }
    }
}
