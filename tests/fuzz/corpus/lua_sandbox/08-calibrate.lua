A
-- Calibration of the angle: reachable, unreachable, every policy, balance R.
for _, v in ipairs{ 5.4, 0.01, 1e6 } do
  print(v, pcall(ava.calibrate_angle, { slope = s, rheology = law, rke = rke, mean_velocity = v, points = 5 }))
end
for _, policy in ipairs{ "clip", "allow", "error" } do
  print(policy, pcall(ava.calibrate_angle, { slope = s, rheology = law, mean_velocity = 4, policy = policy,
    rke = ava.rke.balance{ alpha = 0.3, beta = 1 }, points = 4, angle_tolerance = 1e-6 }))
end
print(pcall(ava.calibrate_angle, { slope = s, rheology = ava.mu_i{}, mean_velocity = 3, points = 4, slip = 0.5 }))
