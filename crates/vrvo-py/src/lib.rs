#![doc = include_str!("../README.md")]

mod args;
mod convert;
mod planners;
mod rvo2;
mod world;

use pyo3::prelude::*;

/// The extension module `vrvo._vrvo`; `python/vrvo/__init__.py` re-exports it as `vrvo`.
#[pymodule]
fn _vrvo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<world::PyWorld>()?;
    m.add_class::<planners::PyVRvo>()?;
    m.add_class::<planners::PyOrca>()?;
    m.add_class::<planners::PyBvc>()?;
    m.add_class::<rvo2::PyRVOSimulator>()?;
    m.add_function(wrap_pyfunction!(rvo2::set_default_planner, m)?)?;
    m.add_function(wrap_pyfunction!(rvo2::default_planner, m)?)?;
    m.add_function(wrap_pyfunction!(world::crowd, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
