A
-- Objects used wrongly: methods on other types, closed objects, odd keys.
print(pcall(p.at, p, "x"), pcall(p.at, p, 1e300), pcall(p.at, p, 0 / 0), p:at(0))
print(pcall(p.at, law, 1), pcall(p.write_csv, p, 5), pcall(law.with, law, { nope = 1 }))
print(pcall(function() return p.nope end), pcall(function() p.u = 5 end))
print(p.u[1], p.z[#p.z], #p.branches, p.problem and p.problem.points)
print(pcall(function() local c <close> = p end), pcall(p.at, p, 1))
print(pcall(ava.solve, { slope = s, rheology = law, rke = rke, [1] = 2 }))
print(pcall(ava.solve, setmetatable({}, { __index = function(t, k) error("index " .. k) end })))
print(pcall(ava.solve, { slope = s, rheology = law, rke = ava.rke.balance{ alpha = 0.3, beta = 1 } }))
