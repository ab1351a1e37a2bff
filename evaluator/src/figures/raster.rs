//! SVG figures to PNG images (resvg, with the system's fonts) and both written to a directory.

use super::Figure;
use anyhow::Context;
use std::path::{Path, PathBuf};

/// Turns SVG documents into PNG images with the system's fonts (loaded once).
pub struct Rasteriser {
    options: resvg::usvg::Options<'static>,
}

impl Default for Rasteriser {
    fn default() -> Rasteriser {
        Rasteriser::new()
    }
}

impl Rasteriser {
    /// Loads the system fonts; the generic sans-serif family becomes the first of DejaVu Sans,
    /// Liberation Sans, Noto Sans or any installed face. Without fonts PNGs have no text (SVGs
    /// are not affected), and a warning says so.
    pub fn new() -> Rasteriser {
        let mut options = resvg::usvg::Options::default();
        let fonts = options.fontdb_mut();
        fonts.load_system_fonts();
        let families: Vec<String> = fonts
            .faces()
            .flat_map(|face| face.families.iter().map(|(name, _)| name.clone()))
            .collect();
        let preferred = ["DejaVu Sans", "Liberation Sans", "Noto Sans"]
            .iter()
            .map(|s| s.to_string())
            .find(|name| families.contains(name))
            .or_else(|| families.first().cloned());
        match preferred {
            Some(family) => fonts.set_sans_serif_family(family),
            None => tracing::warn!("no system fonts: PNG figures will have no text"),
        }
        Rasteriser { options }
    }

    pub fn png(&self, svg: &str) -> anyhow::Result<Vec<u8>> {
        let tree = resvg::usvg::Tree::from_str(svg, &self.options)?;
        let size = tree.size().to_int_size();
        let mut pixmap = resvg::tiny_skia::Pixmap::new(size.width(), size.height())
            .context("an empty figure")?;
        resvg::render(&tree, resvg::tiny_skia::Transform::default(), &mut pixmap.as_mut());
        Ok(pixmap.encode_png()?)
    }
}

/// Writes each figure as `<name>.svg` and `<name>.png` into `directory`; returns the paths.
pub fn write_figures(figures: &[Figure], directory: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(directory)
        .with_context(|| format!("creating {}", directory.display()))?;
    let rasteriser = Rasteriser::new();
    let mut paths = Vec::new();
    for figure in figures {
        let svg = directory.join(format!("{}.svg", figure.name));
        std::fs::write(&svg, &figure.svg)?;
        let png = directory.join(format!("{}.png", figure.name));
        std::fs::write(&png, rasteriser.png(&figure.svg)?)?;
        paths.extend([svg, png]);
    }
    Ok(paths)
}
