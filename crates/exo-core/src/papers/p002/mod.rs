//! Paper 002: neuroadaptive admittance control with intention estimation and sEMG stiffness.
