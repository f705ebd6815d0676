//! Strapdown inertial navigation.
