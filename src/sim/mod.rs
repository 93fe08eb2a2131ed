//! The chapter's world: a seeded simulator of the apartment, the lap and the sensor.
