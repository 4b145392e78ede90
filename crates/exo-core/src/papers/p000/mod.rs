//! Paper 000: a hybrid FES + motor exoskeleton for sit-to-stand (NN-ILC, MPC allocation).
