//! Grasp search over a scene's point cloud with a trained model
