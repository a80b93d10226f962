name: x
	kinematics: cartesian
