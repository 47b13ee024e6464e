//! Arbitrary bytes as a URDF document: it loads or is a `UrdfError`, never a panic; a
//! robot that loads meets the contracts of `aloa_fuzz::check_loaded_robot`.
#![no_main]

use aloa_core::Robot;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(robot) = Robot::from_urdf_str(&text, None, None) {
        aloa_fuzz::check_loaded_robot(&robot);
    }
});
