//! The `vkao` command line (binary only; the library never sees this module).

/// `println!` that never panics: see [`console`].
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::console::out_line(format_args!($($arg)*))
    };
}

/// `eprintln!` that never panics: see [`console`].
macro_rules! warn {
    ($($arg:tt)*) => {
        $crate::cli::console::err_line(format_args!($($arg)*))
    };
}

pub mod args;
pub mod baseline;
pub mod bench;
pub mod bench_path;
pub mod bench_set;
pub mod console;
pub mod count_ops;
pub mod flags;
pub mod path;
pub mod render;
pub mod stress;
pub mod timing;
pub mod view;
