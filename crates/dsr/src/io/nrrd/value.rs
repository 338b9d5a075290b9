//! Parsers for NRRD field values: type names, numbers, per-axis lists and
//! `(a,b,c)` vectors. Errors are messages without the location (the header
//! reader adds the file and line).

use crate::io::DType;

pub(super) fn parse_type(value: &str) -> std::result::Result<DType, String> {
    let v = value.to_ascii_lowercase();
    Ok(match v.as_str() {
        "signed char" | "int8" | "int8_t" => DType::I8,
        "uchar" | "unsigned char" | "uint8" | "uint8_t" => DType::U8,
        "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => DType::I16,
        "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => DType::U16,
        "int" | "signed int" | "int32" | "int32_t" => DType::I32,
        "uint" | "unsigned int" | "uint32" | "uint32_t" => DType::U32,
        "float" => DType::F32,
        "double" => DType::F64,
        "longlong"
        | "long long"
        | "long long int"
        | "signed long long"
        | "signed long long int"
        | "int64"
        | "int64_t"
        | "ulonglong"
        | "unsigned long long"
        | "unsigned long long int"
        | "uint64"
        | "uint64_t" => return Err(format!("64-bit integer type {value:?} is not supported")),
        "block" => return Err("type \"block\" is not supported".into()),
        _ => {
            return Err(format!(
                "unknown type {value:?} (supported: int8, uint8, int16, uint16, int32, uint32, float, double)"
            ))
        }
    })
}

pub(super) fn parse_float(t: &str) -> std::result::Result<f64, String> {
    t.parse::<f64>().map_err(|_| format!("{t:?} is not a number"))
}

/// Splits `value` into exactly `n` whitespace-separated items parsed by `parse`.
pub(super) fn split_axes<T>(
    value: &str,
    n: usize,
    parse: impl Fn(&str) -> std::result::Result<T, String>,
) -> std::result::Result<Vec<T>, String> {
    let items: Vec<&str> = value.split_whitespace().collect();
    if items.len() != n {
        return Err(format!("expected {n} values (one per axis), found {}", items.len()));
    }
    items.into_iter().map(parse).collect()
}

/// Splits a list of `(a,b,c)` vectors and words, allowing spaces inside parentheses.
pub(super) fn tokens(value: &str) -> std::result::Result<Vec<&str>, String> {
    let mut out = Vec::new();
    let mut rest = value.trim_start();
    while !rest.is_empty() {
        let end = if rest.starts_with('(') {
            rest.find(')').map(|i| i + 1).ok_or_else(|| format!("unclosed \"(\" in {value:?}"))?
        } else {
            rest.find(char::is_whitespace).unwrap_or(rest.len())
        };
        out.push(&rest[..end]);
        rest = rest[end..].trim_start();
    }
    Ok(out)
}

/// Parses `(a,b,c)`.
pub(super) fn parse_vector(t: &str) -> std::result::Result<[f64; 3], String> {
    let inner = t
        .trim()
        .strip_prefix('(')
        .and_then(|s| s.strip_suffix(')'))
        .ok_or_else(|| format!("{t:?} is not a vector \"(a,b,c)\""))?;
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("{t:?} has {} components; only 3-D spaces are supported", parts.len()));
    }
    let mut v = [0.0; 3];
    for (c, p) in v.iter_mut().zip(parts) {
        *c = parse_float(p)?;
        if !c.is_finite() {
            return Err(format!("{t:?} is not finite"));
        }
    }
    Ok(v)
}

/// Whether `line` is a `key:=value` pair (its first separator is `:=`, not `: `).
pub(super) fn is_key_value_pair(line: &str) -> bool {
    match (line.find(":="), line.find(": ")) {
        (Some(kv), Some(field)) => kv < field,
        (Some(_), None) => true,
        (None, _) => false,
    }
}

/// The start of a line, for messages.
pub(super) fn preview(line: &str) -> String {
    line.chars().take(40).collect()
}
