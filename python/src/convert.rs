//! Python values to and from TOML values (for `Scenario.from_dict`,
//! `with_values`, `to_dict`) and to 3-vectors, with errors that name the
//! argument at fault: `TypeError` for a wrong type, `ValueError` for a
//! wrong shape.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use tetherquad::physics::so3::V3;

/// A Python value (dict, list, tuple, str, bool, int, float, numpy array or
/// scalar) as a TOML value; `path` names it in errors.
pub fn to_toml_value(ob: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    let at = |p: &str| {
        if p.is_empty() {
            "the scenario".to_string()
        } else {
            p.to_string()
        }
    };
    if ob.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(ob.extract()?));
    }
    if ob.is_instance_of::<PyInt>() {
        let v: i64 = ob
            .extract()
            .map_err(|_| PyValueError::new_err(format!("{}: integer out of range", at(path))))?;
        return Ok(toml::Value::Integer(v));
    }
    if ob.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(ob.extract()?));
    }
    if ob.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(ob.extract()?));
    }
    if let Ok(d) = ob.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{}: keys must be str", at(path))))?;
            let sub = if path.is_empty() {
                k.clone()
            } else {
                format!("{path}.{k}")
            };
            t.insert(k, to_toml_value(&v, &sub)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if ob.is_instance_of::<PyList>() || ob.is_instance_of::<PyTuple>() {
        let items = ob
            .try_iter()?
            .enumerate()
            .map(|(i, v)| to_toml_value(&v?, &format!("{}[{i}]", at(path))))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    // numpy arrays and scalars: their Python form.
    if ob.hasattr("tolist")? {
        let plain = ob.call_method0("tolist")?;
        if !plain.hasattr("tolist")? {
            return to_toml_value(&plain, path);
        }
    }
    Err(PyTypeError::new_err(format!(
        "{}: {} is not a TOML value (use dict, list, str, bool, int, float)",
        at(path),
        ob.get_type().name()?
    )))
}

/// A TOML value as plain Python (dict, list, str, bool, int, float).
pub fn from_toml_value<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.as_str().into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => (*i).into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => (*f).into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => (*b).into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(from_toml_value(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, from_toml_value(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// A float64 numpy array's shape and values (in C order), if `ob` is one:
/// the fast path of the controller callback's state and return values.
fn f64_array(ob: &Bound<'_, PyAny>) -> Option<(Vec<usize>, Vec<f64>)> {
    let a = ob.cast::<PyArrayDyn<f64>>().ok()?;
    let ro = a.try_readonly().ok()?;
    Some((ro.shape().to_vec(), ro.as_array().iter().copied().collect()))
}

/// The numbers of a list or tuple of numbers (bool is not one).
fn plain_numbers(ob: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    ob.try_iter()?
        .map(|x| {
            let x = x?;
            if x.is_instance_of::<PyBool>()
                || !(x.is_instance_of::<PyFloat>() || x.is_instance_of::<PyInt>())
            {
                return Err(PyTypeError::new_err(format!(
                    "{what} must hold numbers, got {}",
                    x.get_type().name()?
                )));
            }
            x.extract::<f64>()
        })
        .collect()
}

/// Numbers from a 1-D sequence (list, tuple, numpy array): `TypeError` if
/// it is not one of numbers, `ValueError` for an array of more dimensions.
fn numbers(ob: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    if ob.is_instance_of::<PyList>() || ob.is_instance_of::<PyTuple>() {
        return plain_numbers(ob, what);
    }
    let shape_error = |shape: &[usize]| {
        PyValueError::new_err(format!(
            "{what} must be 1-D, got an array of shape {shape:?}"
        ))
    };
    if let Some((shape, v)) = f64_array(ob) {
        if shape.len() != 1 {
            return Err(shape_error(&shape));
        }
        return Ok(v);
    }
    if !ob.is_instance_of::<PyString>() && ob.hasattr("tolist")? {
        // Other numpy dtypes: their Python form.
        if let Ok(shape) = ob.getattr("shape").and_then(|s| s.extract::<Vec<usize>>())
            && shape.len() != 1
        {
            return Err(shape_error(&shape));
        }
        let plain = ob.call_method0("tolist")?;
        if plain.is_instance_of::<PyList>() {
            return plain_numbers(&plain, what);
        }
    }
    Err(PyTypeError::new_err(format!(
        "{what} must be a sequence of numbers, got {}",
        ob.get_type().name()?
    )))
}

/// A 3-vector from 3 numbers.
pub fn vec3(ob: &Bound<'_, PyAny>, what: &str) -> PyResult<V3> {
    let v = numbers(ob, what)?;
    if v.len() != 3 {
        return Err(PyValueError::new_err(format!(
            "{what} must have 3 numbers, got {}",
            v.len()
        )));
    }
    Ok(V3::new(v[0], v[1], v[2]))
}

/// `n` 3-vectors from an (n, 3) array or a list of n triples.
pub fn vec3s(ob: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<V3>> {
    if let Some((shape, v)) = f64_array(ob) {
        if shape != [n, 3] {
            return Err(PyValueError::new_err(format!(
                "{what} must have shape ({n}, 3), got {shape:?}"
            )));
        }
        return Ok(v
            .chunks_exact(3)
            .map(|c| V3::new(c[0], c[1], c[2]))
            .collect());
    }
    if ob.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "{what} must be an ({n}, 3) array, got str"
        )));
    }
    let plain = if !(ob.is_instance_of::<PyList>() || ob.is_instance_of::<PyTuple>())
        && ob.hasattr("tolist")?
    {
        ob.call_method0("tolist")?
    } else {
        ob.clone()
    };
    let rows: Vec<Bound<'_, PyAny>> = plain
        .try_iter()
        .map_err(|_| PyTypeError::new_err(format!("{what} must be an ({n}, 3) array")))?
        .collect::<PyResult<_>>()?;
    if rows.len() != n {
        return Err(PyValueError::new_err(format!(
            "{what} must have shape ({n}, 3), got {} rows",
            rows.len()
        )));
    }
    rows.iter()
        .enumerate()
        .map(|(i, r)| vec3(r, &format!("{what}[{i}]")))
        .collect()
}
