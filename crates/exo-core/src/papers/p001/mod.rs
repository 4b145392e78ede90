//! Paper 001: a 2-DOF leg with series elastic actuators and five tracking laws.
