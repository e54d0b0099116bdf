//! An extension module leaves Python's symbols to the interpreter that loads it: on macOS the
//! linker must be told so (`-undefined dynamic_lookup`); elsewhere this adds nothing.

fn main() {
    pyo3_build_config::add_extension_module_link_args();
}
