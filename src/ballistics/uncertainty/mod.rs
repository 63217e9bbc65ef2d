//! How sure the answer is: the uncertain inputs, the landing dispersion and the bivariate
//! normal distribution behind it.

pub mod dispersion;
pub mod inputs;
pub mod normal2d;
