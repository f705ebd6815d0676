//! Artificial fish swarm optimizers.
