//! OME-NGFF multiscale metadata: which arrays of a Zarr group are the
//! levels of an image and where each places its voxels.
//!
//! Read from the group's `.zattrs` (`multiscales`, OME-NGFF 0.4 and
//! earlier, Zarr v2) or `zarr.json` (`attributes.ome.multiscales`,
//! OME-NGFF 0.5, Zarr v3). Axes are in the spec's order `(t, c,) z, y, x`;
//! a level's world position per axis is
//! `multiscale_scale * (dataset_scale * index + dataset_translation) + multiscale_translation`,
//! the dataset-level transformations applied first, as the spec says.

use std::path::Path;

use serde_json::Value;

use crate::{Error, Result};

/// One axis of a multiscale image.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// `x`, `y`, `z`, `c`, `t`, ...
    pub name: String,
    /// `space`, `channel`, `time` (empty when not given).
    pub kind: String,
    /// The unit (`micrometer`, ...; empty when not given).
    pub unit: String,
}

/// One level of a multiscale image as the metadata gives it.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Dataset {
    /// The array's path inside the group.
    pub path: String,
    /// Scale and translation per axis (in the axes' order), composed.
    pub scale: Vec<f64>,
    pub translation: Vec<f64>,
}

/// The first multiscale image of a group.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Multiscale {
    pub name: String,
    pub version: String,
    pub axes: Vec<Axis>,
    pub datasets: Vec<Dataset>,
}

/// The group's attributes (`.zattrs`, or `attributes` of `zarr.json`), if
/// the folder is a group.
pub(super) fn group_attributes(folder: &Path) -> Result<Option<Value>> {
    let read = |p: &Path| -> Result<Value> {
        let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
        serde_json::from_str(&text)
            .map_err(|e| Error::format(p, format!("not valid JSON: {}", crate::error::first_line(&e))))
    };
    let v3 = folder.join("zarr.json");
    if v3.is_file() {
        let meta = read(&v3)?;
        if meta.get("node_type").and_then(Value::as_str) != Some("group") {
            return Ok(None);
        }
        return Ok(Some(meta.get("attributes").cloned().unwrap_or(Value::Null)));
    }
    if folder.join(".zgroup").is_file() {
        let attrs = folder.join(".zattrs");
        return Ok(Some(if attrs.is_file() { read(&attrs)? } else { Value::Null }));
    }
    Ok(None)
}

/// The first multiscale image in a group's attributes, if any; `file`
/// (the metadata file) names errors, which name the field.
pub(super) fn parse(attrs: &Value, file: &Path, warnings: &mut Vec<String>) -> Result<Option<Multiscale>> {
    let (list, outer_version) = match attrs.get("ome") {
        Some(ome) => (ome.get("multiscales"), ome.get("version").and_then(Value::as_str)),
        None => (attrs.get("multiscales"), None),
    };
    let Some(list) = list else { return Ok(None) };
    let bad = |field: &str, what: &str| Error::format(file, format!("OME-Zarr `{field}` {what}"));
    let list = list.as_array().ok_or_else(|| bad("multiscales", "is not a list"))?;
    let ms = list.first().ok_or_else(|| bad("multiscales", "is empty"))?;
    if list.len() > 1 {
        warnings.push(format!("{}: {} multiscale images; read the first", file.display(), list.len()));
    }
    let version = outer_version.or_else(|| ms.get("version").and_then(Value::as_str)).unwrap_or("").to_string();
    let axes = match ms.get("axes") {
        // before 0.4: no axes means z, y, x (0.1, 0.2) ...
        None => ["z", "y", "x"]
            .iter()
            .map(|n| Axis { name: n.to_string(), kind: "space".into(), unit: String::new() })
            .collect(),
        Some(a) => {
            let a = a.as_array().ok_or_else(|| bad("axes", "is not a list"))?;
            a.iter()
                .map(|v| match v {
                    // ... and 0.3 gives names only
                    Value::String(n) => Ok(Axis {
                        name: n.clone(),
                        kind: if ["x", "y", "z"].contains(&n.as_str()) { "space".into() } else { String::new() },
                        unit: String::new(),
                    }),
                    Value::Object(o) => {
                        let s = |k: &str| o.get(k).and_then(Value::as_str).unwrap_or("").to_string();
                        let name = s("name");
                        if name.is_empty() {
                            return Err(bad("axes", "has an axis without a name"));
                        }
                        let mut kind = s("type");
                        if kind.is_empty() && ["x", "y", "z"].contains(&name.as_str()) {
                            kind = "space".into();
                        }
                        Ok(Axis { name, kind, unit: s("unit") })
                    }
                    _ => Err(bad("axes", "holds something that is not an axis")),
                })
                .collect::<Result<Vec<_>>>()?
        }
    };
    let n = axes.len();
    let (ms_scale, ms_translation) =
        transforms(ms.get("coordinateTransformations"), n, "multiscales[0].coordinateTransformations", file)?;
    let datasets =
        ms.get("datasets").and_then(Value::as_array).ok_or_else(|| bad("datasets", "is missing or not a list"))?;
    if datasets.is_empty() {
        return Err(bad("datasets", "is empty"));
    }
    let mut out = Vec::new();
    for (i, d) in datasets.iter().enumerate() {
        let path =
            d.get("path").and_then(Value::as_str).ok_or_else(|| bad(&format!("datasets[{i}].path"), "is missing"))?;
        let field = format!("datasets[{i}].coordinateTransformations");
        let (s, t) = transforms(d.get("coordinateTransformations"), n, &field, file)?;
        let scale = (0..n).map(|a| ms_scale[a] * s[a]).collect();
        let translation = (0..n).map(|a| ms_scale[a] * t[a] + ms_translation[a]).collect();
        out.push(Dataset { path: path.to_string(), scale, translation });
    }
    let name = ms.get("name").and_then(Value::as_str).unwrap_or("").to_string();
    Ok(Some(Multiscale { name, version, axes, datasets: out }))
}

/// The scale and translation of a `coordinateTransformations` list (none:
/// 1 and 0), each of `n` finite numbers; `identity` is allowed.
fn transforms(list: Option<&Value>, n: usize, field: &str, file: &Path) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut scale = vec![1.0; n];
    let mut translation = vec![0.0; n];
    let Some(list) = list else { return Ok((scale, translation)) };
    let bad = |what: String| Error::format(file, format!("OME-Zarr `{field}` {what}"));
    let list = list.as_array().ok_or_else(|| bad("is not a list".into()))?;
    for t in list {
        let kind = t.get("type").and_then(Value::as_str).unwrap_or("");
        let values = |key: &str| -> Result<Vec<f64>> {
            if t.get("path").is_some() {
                return Err(bad(format!("gives the {key} in a file (`path`), which dsr does not read")));
            }
            let v = t.get(key).and_then(Value::as_array).ok_or_else(|| bad(format!("has a {kind} without `{key}`")))?;
            let v: Option<Vec<f64>> = v.iter().map(Value::as_f64).collect();
            match v {
                Some(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
                _ => Err(bad(format!("`{key}` must be {n} finite numbers (one per axis)"))),
            }
        };
        match kind {
            "identity" => {}
            // a scale after a translation would scale it too; the spec puts the scale first
            "scale" => {
                let s = values("scale")?;
                for ((sc, t), v) in scale.iter_mut().zip(translation.iter_mut()).zip(&s) {
                    *sc *= v;
                    *t *= v;
                }
            }
            "translation" => {
                let v = values("translation")?;
                for (t, v) in translation.iter_mut().zip(&v) {
                    *t += v;
                }
            }
            other => {
                return Err(bad(format!("has a transformation of type `{other}`; dsr reads scale and translation")))
            }
        }
    }
    Ok((scale, translation))
}
