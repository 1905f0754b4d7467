//! Scenario values between TOML and Python: numbers, strings, booleans,
//! lists and dicts, in both directions.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A TOML value as the Python object it reads as (tables as dicts, arrays as lists).
pub fn to_py<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => PyString::new(py, s).into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => PyFloat::new(py, *f).into_any(),
        toml::Value::Boolean(b) => PyBool::new(py, *b).to_owned().into_any(),
        toml::Value::Datetime(d) => PyString::new(py, &d.to_string()).into_any(),
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        toml::Value::Table(t) => table_to_py(py, t)?.into_any(),
    })
}

/// A TOML table as a dict.
pub fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, x) in t {
        d.set_item(k, to_py(py, x)?)?;
    }
    Ok(d)
}

/// A Python object as a TOML value, or why it cannot be one. `like` is the
/// value it replaces: an integral float where an integer stood stays an
/// integer (`adc_bits = 12.0`), an int where a float stood becomes a float.
pub fn from_py(obj: &Bound<'_, PyAny>, like: Option<&toml::Value>) -> Result<toml::Value, String> {
    let wants_int = matches!(like, Some(toml::Value::Integer(_)));
    if obj.is_instance_of::<PyBool>() {
        return obj
            .extract::<bool>()
            .map(toml::Value::Boolean)
            .map_err(|e| e.to_string());
    }
    if obj.is_instance_of::<PyString>() {
        return obj
            .extract::<String>()
            .map(toml::Value::String)
            .map_err(|e| e.to_string());
    }
    if obj.is_instance_of::<PyInt>() {
        let i: i64 = obj
            .extract()
            .map_err(|_| "an integer beyond the 64-bit range".to_string())?;
        return Ok(if matches!(like, Some(toml::Value::Float(_))) {
            toml::Value::Float(i as f64)
        } else {
            toml::Value::Integer(i)
        });
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        let like_t = like.and_then(|l| l.as_table());
        for (k, x) in d.iter() {
            let k: String = k.extract().map_err(|_| "a dict key that is not a string")?;
            let v = from_py(&x, like_t.and_then(|t| t.get(&k)))?;
            t.insert(k, v);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>()
        || obj.is_instance_of::<PyTuple>()
        || obj.hasattr("tolist").unwrap_or(false)
    {
        // A NumPy array or scalar reads as its `tolist()`.
        let list = if obj.hasattr("tolist").unwrap_or(false) {
            obj.call_method0("tolist").map_err(|e| e.to_string())?
        } else {
            obj.clone()
        };
        if !(list.is_instance_of::<PyList>() || list.is_instance_of::<PyTuple>()) {
            return from_py(&list, like);
        }
        let like_a = like.and_then(|l| l.as_array());
        let mut out = Vec::new();
        for (i, x) in list.try_iter().map_err(|e| e.to_string())?.enumerate() {
            let x = x.map_err(|e| e.to_string())?;
            out.push(from_py(&x, like_a.and_then(|a| a.get(i).or(a.first())))?);
        }
        return Ok(toml::Value::Array(out));
    }
    if let Ok(f) = obj.extract::<f64>() {
        if wants_int && f.is_finite() && f.fract() == 0.0 && f.abs() < 9.0e15 {
            return Ok(toml::Value::Integer(f as i64));
        }
        return Ok(toml::Value::Float(f));
    }
    let type_name = obj
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "a {type_name} is not a scenario value (numbers, strings, booleans, lists and dicts are)"
    ))
}
