//! The exceptions: `asmw.AsmwError` and one subclass per library layer, each carrying the
//! library's message; bad arguments are `ValueError`.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    asmw,
    AsmwError,
    PyException,
    "An error of the asmw library."
);
create_exception!(
    asmw,
    MeshError,
    AsmwError,
    "A mesh that cannot be read or repaired."
);
create_exception!(
    asmw,
    DescriptorError,
    AsmwError,
    "A descriptor or spectrum that cannot be computed."
);
create_exception!(asmw, MatchError, AsmwError, "A map that cannot be made.");

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AsmwError", py.get_type::<AsmwError>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("DescriptorError", py.get_type::<DescriptorError>())?;
    m.add("MatchError", py.get_type::<MatchError>())?;
    Ok(())
}

/// A library error as the matching Python exception.
pub trait ToPyErr {
    fn to_py(self) -> PyErr;
}

impl ToPyErr for asmw_mesh::MeshError {
    fn to_py(self) -> PyErr {
        MeshError::new_err(self.to_string())
    }
}

impl ToPyErr for asmw_descriptor::DescriptorError {
    fn to_py(self) -> PyErr {
        DescriptorError::new_err(self.to_string())
    }
}

impl ToPyErr for asmw_match::MatchError {
    fn to_py(self) -> PyErr {
        MatchError::new_err(self.to_string())
    }
}

impl ToPyErr for asmw_eval::EvalError {
    fn to_py(self) -> PyErr {
        AsmwError::new_err(self.to_string())
    }
}

pub fn library_error(e: impl ToPyErr) -> PyErr {
    e.to_py()
}
