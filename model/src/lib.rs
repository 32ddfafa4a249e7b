//! Robot and object models: URDF loading, kinematics, centroidal dynamics, collision geometry.
