//! The fmi3 entry points this FMU does not support (Model Exchange, Scheduled Execution,
//! clocks, derivatives, other variable types): each logs and returns fmi3Error.
//! Generated from fmi3FunctionTypes.h (FMI 3.0) so every symbol the standard names exists.

mod modes;
mod values;
