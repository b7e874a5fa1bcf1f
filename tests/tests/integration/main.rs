//! The integration tests, one module a subject, in one test binary: it links the
//! workspace once, and the harness runs the tests of every module side by side.

mod cli;
mod fit;
mod operators;
mod robustness;
mod solid;
mod study;
mod thermal;
mod validation;
mod verify_operators;
