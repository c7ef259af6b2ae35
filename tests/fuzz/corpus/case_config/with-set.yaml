chief: {altitude_km: 750}
deputy: {mass_kg: 350, isp_s: 762.6568, thrust_accel_mps2: 1.0e-4}
maneuver: {revolutions: 2, roe_initial_m: [100, 0, 0, 0], roe_final_m: [100, 1000, 0, 0]}
solver: {jacobian: finite_difference, max_iterations: 30}
output: {trajectory_samples: 11}
guess: {lambda0: [1, 2, 3, 4], lambda_m0: 1.0, reach_direction: [0, 1, 0, 0, 0, 0]}
#--set
deputy.thrust_N=0.05
maneuver.roe_final_m[1]=-4000
chief.semi_major_axis_km=7000
