-- rheologies.lua: seven constitutive laws on one slope; which give plug flow?
--
-- Question.  On the same slope and depth, how do the velocity profiles of
-- the classic laws (Newtonian, Bingham, Coulomb-viscous, Bagnold, mu(I))
-- differ from the paper's Buser-Bartelt law with random kinetic energy R,
-- and which of them produce a plug, a rigid top layer with gdot = 0?
--
-- Assumptions.  Slope 25 deg, flow height h = 1 m, rho = 350 kg/m^3,
-- g = 9.81 m/s^2, no slip.  Viscosity m = 200 Pa s (the paper's value) for
-- the n = 1 laws; Bingham cohesion a = 500 Pa; Coulomb friction b = 0.3;
-- Bagnold (n = 2) m = 50 Pa s^2; mu(I) with mu_s = 0.38, mu_2 = 0.64,
-- I0 = 0.279 (Jop, Forterre & Pouliquen 2006) and snow granules of
-- d = 5 cm, rho_p = 917 kg/m^3.  Buser-Bartelt: q = 1/s and a tail-like
-- R confined to the base: R falls linearly from 3000 J/m^3 at the bed to 0
-- at z = 0.2 m and is 0 above (R_m = 300 J/m^3; ava.rke.table), once with
-- b = 0.45 just below tan(25 deg) = 0.466 (policy clip) and once with
-- b = 0.50 above it, where the basal layer can only move if m' > m is
-- allowed (policy allow).  (An exponential R is never exactly 0: under
-- allow, its tail would let a sub-millimetre surface skin slide too.)
--
-- What to look at.  The table: plug thickness, and the shape factors
-- u(h)/U_m (1 for a block, 3/2 Newtonian, 5/3 Bagnold).  The printed
-- explanation says for each law why it has a plug or not: only Bingham
-- (cohesion) and the Buser-Bartelt law with b > tan(phi) (R confined to
-- the base) have one.  The plot (out/rheologies.png) overlays u/U_m and
-- gdot h/U_m against z/h; Coulomb-viscous lies on the Newtonian curve and
-- mu(I) on Bagnold's, since the Coulomb term only rescales the stress.
--
-- Run:  avashear scenarios/rheologies.lua [out=DIR] [plot=yes|no|text]
--       [points=N]

local ava = require "avashear"

local format = string.format

local options = { out = "out", plot = "yes", points = 401 }
options = ava.scenario.options("rheologies", options, ...)

-- Breaks text into lines of at most `width` characters, each indented.
local function wrap(text, indent, width)
  local lines, line = {}, indent
  for word in text:gmatch("%S+") do
    if #line + #word + 1 > width and line ~= indent then
      lines[#lines + 1] = line
      line = indent
    end
    line = line .. (line == indent and "" or " ") .. word
  end
  lines[#lines + 1] = line
  return table.concat(lines, "\n")
end

local ANGLE, HEIGHT = 25, 1.0            -- slope [deg], flow height [m]
local DENSITY, GRAVITY = 350, 9.81       -- [kg/m^3], [m/s^2]
local slope = ava.slope{ angle = ANGLE, height = HEIGHT, density = DENSITY,
                         gravity = GRAVITY }
local sin_phi = math.sin(math.rad(ANGLE))
local tan_phi = math.tan(math.rad(ANGLE))
local basal_stress = DENSITY * GRAVITY * sin_phi * HEIGHT   -- S(0) [Pa]

local parameters = {
  viscosity = 200, cohesion = 500, friction = 0.3, bagnold_viscosity = 50,
  mu_s = 0.38, mu_2 = 0.64, i0 = 0.279, grain_diameter = 0.05,
  particle_density = 917, production_decay = 1.0, basal_rke = 3000,
  rke_top = 0.2, bb_friction = 0.45, bb_friction_jammed = 0.50,
}
local P = parameters
-- R(z) = R(0) (1 - z/0.2 m) below 0.2 m, 0 above [J/m^3].
local tail_rke = ava.rke.table{ z = { 0, P.rke_top, HEIGHT },
                                value = { P.basal_rke, 0, 0 } }

-- Each case: the law, its R, the policy, and why it has a plug or not.
local cases = {
  { name = "Newtonian",
    rheology = ava.newtonian{ viscosity = P.viscosity },
    why = "no yield stress: any stress S > 0 shears, so gdot > 0 up to the "
          .. "surface (parabolic u)." },
  { name = "Bingham",
    rheology = ava.bingham{ cohesion = P.cohesion, viscosity = P.viscosity },
    why = format("the yield stress a = %g Pa is constant while S = rho g "
                 .. "sin(phi) (h - z) falls to 0 at the surface, so the top "
                 .. "a/(rho g sin phi) = %.4f m is rigid: a plug.",
                 P.cohesion, P.cohesion / (DENSITY * GRAVITY * sin_phi)) },
  { name = "Coulomb-viscous",
    rheology = ava.coulomb_viscous{ friction = P.friction,
                                    viscosity = P.viscosity },
    why = format("the yield stress b N grows with depth exactly like S (both "
                 .. "~ h - z): S/(b N) = tan(phi)/b = %.3f at every height, so "
                 .. "the whole column flows (here) or none does; never a plug.",
                 tan_phi / P.friction) },
  { name = "Bagnold",
    rheology = ava.bagnold{ viscosity = P.bagnold_viscosity },
    why = "no yield stress (S = m gdot^2): shears up to the surface, with "
          .. "u ~ h^1.5 - (h - z)^1.5." },
  { name = "mu(I)",
    rheology = ava.mu_i{ mu_s = P.mu_s, mu_2 = P.mu_2, i0 = P.i0,
                         grain_diameter = P.grain_diameter,
                         particle_density = P.particle_density },
    why = format("S/N = tan(phi) = %.3f at every height fixes mu(I) and so I: "
                 .. "gdot ~ sqrt(N) ~ sqrt(h - z), a Bagnold-shaped profile; "
                 .. "mu_s < tan(phi) < mu_2, so no plug (below mu_s nothing "
                 .. "would move at all).", tan_phi) },
  { name = "Buser-Bartelt, b < tan",
    rheology = ava.buser_bartelt{ friction = P.bb_friction,
                                  viscosity = P.viscosity,
                                  production_decay = P.production_decay },
    rke = tail_rke,
    why = format("b = %g < tan(phi): S > b N everywhere, so no plug; but the "
                 .. "excess S - b N is small and R (below %g m) thins the "
                 .. "basal layer: plug-like, the upper layer rides on it.",
                 P.bb_friction, P.rke_top) },
  { name = "Buser-Bartelt, b > tan",
    rheology = ava.buser_bartelt{ friction = P.bb_friction_jammed,
                                  viscosity = P.viscosity,
                                  production_decay = P.production_decay },
    rke = tail_rke, policy = "allow",
    why = format("b = %g > tan(phi): S < b N everywhere; without R the layer "
                 .. "is jammed.  Where 2 sqrt(m q R) > b N - S the basal "
                 .. "layer moves, a true plug (a = 0) rides on top, as the "
                 .. "paper proposes; but moving there needs m' > m (policy "
                 .. "allow, reported as over-thinned), which eq. 32 forbids.",
                 P.bb_friction_jammed) },
}

local profiles, labels, results = {}, {}, { cases = {}, parameters = P,
  angle = ANGLE, height = HEIGHT, density = DENSITY, gravity = GRAVITY,
  files = {} }
for i, case in ipairs(cases) do
  local p = assert(ava.solve{ slope = slope, rheology = case.rheology,
                              rke = case.rke, policy = case.policy or "clip",
                              points = options.points })
  profiles[i], labels[i] = p, case.name
  local r = { name = case.name, why = case.why }
  for _, column in ipairs(ava.compare.columns) do
    r[column.key] = p[column.key]
  end
  r.overthin_thickness = p.overthin_thickness
  r.gravity_work = p.gravity_work
  results.cases[i] = r
  results.cases[case.name] = r
end

print(format("Seven laws on one slope: phi = %g deg, h = %g m, rho = %g kg/m^3;"
             .. " basal stress S(0) = %.1f Pa", ANGLE, HEIGHT, DENSITY,
             basal_stress))
print()
for _, case in ipairs(cases) do
  print((wrap(tostring(case.rheology), "    ", 79):gsub("^    ", "  ", 1)))
end
print()
local comparison = ava.compare{ labels = labels,
  extra = { { key = "overthin_thickness", title = "m' > m\nthickness",
              unit = "m" } },
  table.unpack(profiles) }
print(comparison)
print()
print("Which give plug flow, and why:")
for i, case in ipairs(cases) do
  local plug = results.cases[i].plug_thickness
  print(format("  %s: %s", case.name,
               plug > 0 and format("plug of %.4f m", plug) or "no plug"))
  print(wrap(case.why, "      ", 79))
end
print()

if options.plot ~= "no" then
  os.execute("mkdir -p '" .. options.out:gsub("'", "'\\''") .. "'")
  local picture = assert(ava.plot{
    file = options.out .. "/rheologies.png", labels = labels,
    quantities = { "u", "shear_rate" }, normalise = true,
    title = format("Seven laws, phi = %g deg, h = %g m", ANGLE, HEIGHT),
    table.unpack(profiles) })
  results.files.plot = picture.file
  print(tostring(picture))
  if options.plot == "text" then
    ava.plot{ labels = labels, normalise = true, table.unpack(profiles) }
  end
end

return results
