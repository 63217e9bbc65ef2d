//! airdrop-planner: mission planning for cargo drops from low-speed aircraft and UAVs.

pub mod ballistics;
