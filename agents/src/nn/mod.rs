//! Neural-network pieces the learners share: the multi-layer perceptron and a saveable Adam.
//!
//! Contract: nothing here knows an algorithm; [`mlp::Mlp`] builds a tanh/ReLU MLP on a var store
//! path and [`adam::Adam`] is Adam whose moments and step count are named tensors, so a learner's
//! checkpoint holds its optimiser and a resume is exact (used by the phase detector, MEDIRL,
//! SMEIRL, the intent networks, InfoGAIL and PPO/TRPO's value network).

pub mod adam;
pub mod mlp;
