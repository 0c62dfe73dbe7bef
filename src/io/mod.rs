//! File formats exchanged with the DualSPHysics tool chain.
pub mod atomic;
pub mod bi4;
pub mod case_bi4;
pub mod case_xml;
pub mod gencase_save;
pub mod part_extra;
pub mod part_output;
pub mod run_logs;
pub mod solver_case;
pub mod vtk_legacy;
