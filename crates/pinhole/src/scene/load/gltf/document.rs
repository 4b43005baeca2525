//! The glTF file's bytes: the GLB container split into its JSON and BIN
//! chunks, URIs resolved inside the model's folder (never outside it) or
//! decoded from base64 data URIs, and the buffers they give.
//!
//! Read by the entry points (`mod.rs`); the buffers are consumed by the
//! accessor reader (`accessors.rs`).

use std::path::{Component, Path, PathBuf};

use base64::Engine as _;

use super::Loader;
use crate::error::{Error, Result};

/// Splits a GLB container into its JSON chunk and optional BIN chunk,
/// checking every length against the bytes present (a truncated file is a
/// parse error, never a short read).
pub(super) fn split_glb<'a>(path: &Path, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>)> {
    let bad = |m: String| Error::parse(path, format!("malformed GLB: {m}"));
    let u32_at = |at: usize| -> Option<u32> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let (Some(version), Some(length)) = (u32_at(4), u32_at(8)) else {
        return Err(bad(format!(
            "{} bytes, shorter than the 12-byte header (truncated file?)",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(bad(format!("container version {version}, expected 2")));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(bad(format!(
            "header says {length} bytes but the file has {} (truncated file?)",
            bytes.len()
        )));
    }
    let bytes = &bytes[..length];
    let mut at = 12;
    let mut chunks = Vec::new();
    while at < length {
        let (Some(len), Some(kind)) = (u32_at(at), u32_at(at + 4)) else {
            return Err(bad(format!("chunk header at byte {at} is cut short")));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&e| e <= length)
            .ok_or_else(|| {
                bad(format!(
                    "chunk at byte {at} claims {len} bytes, past the end of the file (truncated file?)"
                ))
            })?;
        chunks.push((kind, &bytes[start..end]));
        // Chunks are 4-byte aligned; a last chunk may omit the padding.
        at = (end + 3) & !3;
    }
    const JSON: u32 = 0x4E4F_534A;
    const BIN: u32 = 0x004E_4942;
    match chunks.first() {
        Some(&(JSON, json)) => {
            let bin = chunks.get(1).filter(|c| c.0 == BIN).map(|c| c.1);
            Ok((json, bin))
        }
        Some(_) => Err(bad("the first chunk is not JSON".into())),
        None => Err(bad("no JSON chunk".into())),
    }
}

/// Percent-decodes a URI path (`%20` → space); malformed escapes stay.
pub(super) fn percent_decode(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3])
                .ok()
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(v) = hex {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

impl Loader {
    /// Resolves a URI relative to the model's folder, refusing absolute
    /// paths, other schemes and `..`, and (after following links) anything
    /// that lands outside the folder. A file not found as written is looked
    /// up ignoring letter case (`paths::find`, with a warning).
    pub(super) fn resolve(&self, what: &str, uri: &str) -> Result<PathBuf> {
        let escapes = || {
            self.parse(format!(
                "{what}: uri '{uri}' leaves the model's folder (only relative paths inside it are allowed)"
            ))
        };
        if uri.contains("://") || uri.starts_with('/') || uri.starts_with('\\') {
            return Err(escapes());
        }
        let decoded = String::from_utf8(percent_decode(uri))
            .map_err(|_| self.parse(format!("{what}: uri '{uri}' is not UTF-8")))?;
        let relative = Path::new(&decoded);
        if decoded.contains('\\')
            || decoded.contains(':')
            || relative
                .components()
                .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(escapes());
        }
        let mut full = self.folder.join(relative);
        // Written on a case-insensitive file system? Take the one match.
        let found = crate::scene::load::paths::find(&full);
        if let Some(w) = found.warning(&format!("{what}: uri '{uri}'")) {
            self.path_warnings.borrow_mut().push(w);
        }
        if let crate::scene::load::paths::Found::Case(p) = found {
            full = p;
        }
        // Links inside the folder may still point out of it.
        if let (Ok(real), Ok(base)) = (full.canonicalize(), self.folder.canonicalize()) {
            if !real.starts_with(&base) {
                return Err(escapes());
            }
        }
        Ok(full)
    }

    /// The bytes of a URI: a base64 data URI or a file in the folder.
    pub(super) fn uri_bytes(&self, what: &str, uri: &str) -> Result<Vec<u8>> {
        if let Some(rest) = uri.strip_prefix("data:") {
            let (header, data) = rest
                .split_once(',')
                .ok_or_else(|| self.parse(format!("{what}: data URI without a comma")))?;
            if !header.ends_with(";base64") {
                return Err(Error::Unsupported(format!(
                    "{}: {what}: only base64 data URIs are supported",
                    self.path.display()
                )));
            }
            return base64::engine::general_purpose::STANDARD
                .decode(data.trim())
                .map_err(|e| self.parse(format!("{what}: bad base64 in data URI: {e}")));
        }
        let file = self.resolve(what, uri)?;
        crate::scene::load::read_file(&file)
    }

    pub(super) fn load_buffers(
        &mut self,
        doc: &gltf::Document,
        mut bin: Option<Vec<u8>>,
    ) -> Result<()> {
        for buffer in doc.buffers() {
            let what = format!("buffer {}", buffer.index());
            let data = match buffer.source() {
                gltf::buffer::Source::Bin => bin.take().ok_or_else(|| {
                    self.parse(format!("{what} is the GLB's BIN chunk, which is missing"))
                })?,
                gltf::buffer::Source::Uri(uri) => self.uri_bytes(&what, uri)?,
            };
            if data.len() < buffer.length() {
                return Err(self.parse(format!(
                    "{what}: byteLength {} but only {} bytes present",
                    buffer.length(),
                    data.len()
                )));
            }
            self.buffers.push(data);
        }
        Ok(())
    }
}
