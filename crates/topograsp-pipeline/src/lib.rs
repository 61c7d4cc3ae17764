//! The staged, cached, resumable grasp-evaluation experiment and its reports
