//! Python objects for looking inside: clip and slice dicts with the keys of
//! the scene file's `[[clips]]` and `[[slices]]` tables, turned into TOML
//! values and read by the same schema and builders as a scene file, so the
//! keys, defaults and checks are the same.

use dsr::scene::desc::{ClipDesc, SliceDesc};
use dsr::scene::{Clip, Slice, Volume};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use crate::convert::repr;

/// `obj` (a dict, list, tuple, str, bool, int, float, numpy array or
/// scalar) as a TOML value; `key` names it in messages.
pub fn to_toml(obj: &Bound<'_, PyAny>, key: &str) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(match obj.extract::<i64>() {
            Ok(i) => toml::Value::Integer(i),
            Err(_) => toml::Value::Float(obj.extract()?),
        });
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let name: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{key}: keys must be strings, got {}", repr(&k))))?;
            let value = to_toml(&v, &format!("{key}.{name}"))?;
            table.insert(name, value);
        }
        return Ok(toml::Value::Table(table));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() || obj.hasattr("tolist")? {
        let obj = if obj.hasattr("tolist")? { obj.call_method0("tolist")? } else { obj.clone() };
        if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
            let items = obj
                .try_iter()?
                .enumerate()
                .map(|(i, item)| to_toml(&item?, &format!("{key}[{i}]")))
                .collect::<PyResult<Vec<_>>>()?;
            return Ok(toml::Value::Array(items));
        }
        // a numpy scalar's tolist() is a Python scalar
        return to_toml(&obj, key);
    }
    Err(PyTypeError::new_err(format!("{key}: cannot use {} as a scene value", repr(obj))))
}

/// One dict, or a list of dicts (`None`: none), each with `volume` set to
/// `volume` where it names none (here and in its `cap_texture`), as TOML tables.
fn tables(obj: Option<&Bound<'_, PyAny>>, what: &str, volume: &str) -> PyResult<Vec<toml::Value>> {
    let Some(obj) = obj else { return Ok(Vec::new()) };
    let items: Vec<Bound<'_, PyAny>> =
        if obj.cast::<PyDict>().is_ok() { vec![obj.clone()] } else { obj.try_iter()?.collect::<PyResult<_>>()? };
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let key = format!("{what}[{i}]");
        let mut v = to_toml(item, &key)?;
        let Some(t) = v.as_table_mut() else {
            return Err(PyTypeError::new_err(format!("{key} must be a dict, got {}", repr(item))));
        };
        if what == "slices" {
            t.entry("volume").or_insert_with(|| volume.into());
        }
        if let Some(tex) = t.get_mut("cap_texture").and_then(toml::Value::as_table_mut) {
            tex.entry("volume").or_insert_with(|| volume.into());
        }
        out.push(v);
    }
    Ok(out)
}

/// The clips of `clip` (a dict with the keys of `[[clips]]`, or a list of
/// them) over `volumes`; a `cap_texture` without `volume` textures with the
/// first volume.
pub fn clips_from_py(clip: Option<&Bound<'_, PyAny>>, volumes: &[Volume]) -> PyResult<Vec<Clip>> {
    let names: Vec<&str> = volumes.iter().map(|v| v.name.as_str()).collect();
    let first = names.first().copied().unwrap_or("volume");
    tables(clip, "clips", first)?
        .into_iter()
        .enumerate()
        .map(|(i, t)| {
            let key = format!("clips[{i}]");
            let d: ClipDesc = t.try_into().map_err(|e| PyValueError::new_err(format!("{key}: {}", de_msg(&e))))?;
            d.build(&key, &names, volumes).map_err(PyValueError::new_err)
        })
        .collect()
}

/// The slices of `slices` (a dict with the keys of `[[slices]]`, or a list
/// of them; `volume` defaults to the first volume) over `volumes`.
pub fn slices_from_py(slices: Option<&Bound<'_, PyAny>>, volumes: &[Volume]) -> PyResult<Vec<Slice>> {
    let names: Vec<&str> = volumes.iter().map(|v| v.name.as_str()).collect();
    let first = names.first().copied().unwrap_or("volume");
    tables(slices, "slices", first)?
        .into_iter()
        .enumerate()
        .map(|(i, t)| {
            let key = format!("slices[{i}]");
            let d: SliceDesc = t.try_into().map_err(|e| PyValueError::new_err(format!("{key}: {}", de_msg(&e))))?;
            d.build(&key, &names, volumes).map_err(PyValueError::new_err)
        })
        .collect()
}

/// A deserialisation error's message, one line.
fn de_msg(e: &toml::de::Error) -> String {
    e.message().trim().replace('\n', " ")
}
