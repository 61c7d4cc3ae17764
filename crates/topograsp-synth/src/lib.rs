//! Simulated depth-camera scenes of objects on a table, labelled by the thesis's grasp rule
