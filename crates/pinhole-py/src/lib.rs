use pyo3::prelude::*; #[pymodule] fn _pinhole(_m: &Bound<'_, PyModule>) -> PyResult<()> { Ok(()) }
