//! Test helpers: an RNG that plays back chosen U(0, 1) values, so that expected moves can be
//! computed by hand.

use rand::RngCore;

/// Returns the scripted values of [`crate::space::u01`] in order, then repeats the last one.
pub(crate) struct Scripted {
    values: Vec<u64>,
    next: usize,
}

impl Scripted {
    /// `us` must be multiples of 2^-53 in [0, 1) to come back exactly.
    pub(crate) fn new(us: &[f64]) -> Self {
        let values = us
            .iter()
            .map(|&u| ((u * (1u64 << 53) as f64) as u64) << 11)
            .collect();
        Scripted { values, next: 0 }
    }

    /// How many values were drawn so far.
    pub(crate) fn drawn(&self) -> usize {
        self.next
    }
}

impl RngCore for Scripted {
    fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 32) as u32
    }

    fn next_u64(&mut self) -> u64 {
        let i = self.next.min(self.values.len() - 1);
        self.next += 1;
        self.values[i]
    }

    fn fill_bytes(&mut self, dst: &mut [u8]) {
        for chunk in dst.chunks_mut(8) {
            let v = self.next_u64().to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
    }
}
