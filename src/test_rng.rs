//! The seeded generators of the unit tests' property loops: Marsaglia's xorshift,
//! 64-bit (13, 7, 17) and 32-bit (13, 17, 5). Written out, not the `rand` crates:
//! a seeded loop must draw the same sequence on every machine and every version,
//! and these are a few lines each. Test builds only.

/// 64-bit xorshift (shifts 13, 7, 17); the seed must not be 0.
pub struct XorShift64(pub u64);

impl XorShift64 {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    /// Uniform in [0, 1): the top 24 bits.
    pub fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A unit vector: a point of the cube [-1, 1)^3 farther than 0.1 from its
    /// center, normalized (not uniform on the sphere; the loops need spread, not a
    /// distribution).
    pub fn unit_vector(&mut self) -> glam::Vec3 {
        loop {
            let v = glam::Vec3::new(self.unit(), self.unit(), self.unit()) * 2.0 - 1.0;
            if v.length() > 0.1 {
                break v.normalize();
            }
        }
    }
}

/// 32-bit xorshift (shifts 13, 17, 5); the seed must not be 0.
pub struct XorShift32(pub u32);

impl XorShift32 {
    pub fn next(&mut self) -> u32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        self.0
    }
}
