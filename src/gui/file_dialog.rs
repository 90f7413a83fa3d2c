//! A file dialog inside the panel: browse the folders and pick a file of the given extensions.
//!
//! Takes a starting path and the extensions it lists (case-insensitive); produces the chosen
//! file's path. A folder is read when the dialog opens it (not every frame), its folders first,
//! then its matching files, each sorted by name; hidden entries (a leading dot) are left out.
//! A folder that cannot be read shows why, and the dialog stays usable.

use std::path::{Path, PathBuf};

use bevy_egui::egui::{self, Color32, RichText};

/// One entry of a listed folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct FolderEntry {
    /// The file or folder name.
    pub name: String,
    /// Whether it is a folder.
    pub is_folder: bool,
}

/// The folders and the files with one of `extensions` in `folder`: folders first, then files,
/// each sorted by name; hidden entries left out.
pub(super) fn list_folder(folder: &Path, extensions: &[&str]) -> Result<Vec<FolderEntry>, String> {
    let read = std::fs::read_dir(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    let mut entries: Vec<FolderEntry> = read
        .filter_map(Result::ok)
        .filter_map(|entry| {
            let name = entry.file_name().to_str()?.to_string();
            if name.starts_with('.') {
                return None;
            }
            // Follows links: a link to a folder is a folder.
            let is_folder = entry.path().is_dir();
            let matches = Path::new(&name)
                .extension()
                .and_then(|e| e.to_str())
                .is_some_and(|e| extensions.iter().any(|x| x.eq_ignore_ascii_case(e)));
            (is_folder || matches).then_some(FolderEntry { name, is_folder })
        })
        .collect();
    entries.sort_by(|a, b| b.is_folder.cmp(&a.is_folder).then(a.name.cmp(&b.name)));
    Ok(entries)
}

/// An open file dialog: the folder shown and its entries.
#[derive(Debug)]
pub(super) struct FileDialog {
    folder: PathBuf,
    extensions: &'static [&'static str],
    listing: Result<Vec<FolderEntry>, String>,
}

impl FileDialog {
    /// A dialog listing `extensions`, opened at the folder of `path` (a file or a folder), else
    /// at the working directory.
    pub fn open(path: &str, extensions: &'static [&'static str]) -> Self {
        let path = Path::new(path.trim());
        let folder = if path.is_dir() {
            path.to_path_buf()
        } else {
            path.parent()
                .filter(|p| p.is_dir())
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
        };
        let mut dialog = Self {
            folder: PathBuf::new(),
            extensions,
            listing: Ok(Vec::new()),
        };
        dialog.show_folder(folder);
        dialog
    }

    /// Shows `folder` (read once, now).
    fn show_folder(&mut self, folder: PathBuf) {
        // An absolute folder, so that "up" always has somewhere to go.
        self.folder = std::fs::canonicalize(&folder).unwrap_or(folder);
        self.listing = list_folder(&self.folder, self.extensions);
    }

    /// The entries of the folder shown, or why it could not be read.
    #[cfg(test)]
    pub fn listing(&self) -> &Result<Vec<FolderEntry>, String> {
        &self.listing
    }

    /// Opens the folder above (nothing at the root).
    pub fn up(&mut self) {
        if let Some(parent) = self.folder.parent().map(Path::to_path_buf) {
            self.show_folder(parent);
        }
    }

    /// Chooses `entry` of the listing: a folder is opened (`None`), a file is returned.
    pub fn choose(&mut self, entry: &FolderEntry) -> Option<PathBuf> {
        let path = self.folder.join(&entry.name);
        if entry.is_folder {
            self.show_folder(path);
            None
        } else {
            Some(path)
        }
    }

    /// Draws the dialog as a window of `ctx`; returns the chosen file, and whether the dialog
    /// stays open.
    pub fn show(&mut self, ctx: &egui::Context, title: &str) -> (Option<PathBuf>, bool) {
        let mut open = true;
        let mut chosen = None;
        let mut clicked = None;
        let mut up = false;
        egui::Window::new(title)
            .open(&mut open)
            .default_width(360.0)
            .show(ctx, |ui| {
                ui.horizontal(|ui| {
                    up = ui.button("⬆ up").clicked();
                    ui.label(RichText::new(self.folder.display().to_string()).monospace());
                });
                ui.separator();
                egui::ScrollArea::vertical()
                    .max_height(260.0)
                    .show(ui, |ui| match &self.listing {
                        Err(e) => {
                            ui.label(RichText::new(e).color(Color32::LIGHT_RED));
                        }
                        Ok(entries) if entries.is_empty() => {
                            ui.label(
                                RichText::new(format!(
                                    "no folders or .{} files here",
                                    self.extensions.join("/.")
                                ))
                                .weak(),
                            );
                        }
                        Ok(entries) => {
                            for entry in entries {
                                let label = if entry.is_folder {
                                    format!("📁 {}/", entry.name)
                                } else {
                                    entry.name.clone()
                                };
                                if ui.selectable_label(false, label).clicked() {
                                    clicked = Some(entry.clone());
                                }
                            }
                        }
                    });
            });
        if up {
            self.up();
        } else if let Some(entry) = clicked {
            chosen = self.choose(&entry);
        }
        let stays = open && chosen.is_none();
        (chosen, stays)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_folders_then_matching_files_and_walks_the_tree() {
        let root = std::env::temp_dir().join(format!("bevy_ocean_dialog_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(root.join("skies/night")).unwrap();
        for file in ["b.HDR", "a.exr", "c.png", ".hidden.exr", "skies/dusk.exr"] {
            std::fs::write(root.join(file), b"").unwrap();
        }
        let names = |listing: &Result<Vec<FolderEntry>, String>| -> Vec<String> {
            listing
                .as_ref()
                .unwrap()
                .iter()
                .map(|e| e.name.clone())
                .collect()
        };
        const SKIES: &[&str] = &["exr", "hdr"];
        // Opened at a file's path: its folder.
        let mut dialog = FileDialog::open(root.join("a.exr").to_str().unwrap(), SKIES);
        assert_eq!(names(dialog.listing()), ["skies", "a.exr", "b.HDR"]);
        let skies = dialog.listing().as_ref().unwrap()[0].clone();
        assert!(skies.is_folder);
        assert_eq!(dialog.choose(&skies), None);
        assert_eq!(names(dialog.listing()), ["night", "dusk.exr"]);
        let dusk = dialog.listing().as_ref().unwrap()[1].clone();
        let chosen = dialog.choose(&dusk).unwrap();
        assert_eq!(
            chosen.canonicalize().unwrap(),
            root.join("skies/dusk.exr").canonicalize().unwrap()
        );
        dialog.up();
        assert_eq!(names(dialog.listing()), ["skies", "a.exr", "b.HDR"]);
        // A path that is not there opens the working directory; a folder that cannot be read
        // says why.
        let dialog = FileDialog::open("/nonexistent/sky.exr", SKIES);
        assert!(dialog.listing().is_ok());
        let error = list_folder(&root.join("missing"), SKIES).unwrap_err();
        assert!(error.contains("missing"), "{error}");
        std::fs::remove_dir_all(&root).unwrap();
    }
}
