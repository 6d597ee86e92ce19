-- avashear.options: the option lists of the public functions (names, types, units, defaults, ranges).
--
-- One table keyed by public name ("slope", "bingham", "rke.exponential",
-- "solve", ..., and "Profile", "Profile:at", ... for objects and methods).
-- Each value is { summary =, example =, options = { option, ... } } where an
-- option is
--   { name =, type =, unit =, default =, range =, doc =, required =, excludes = }
-- type: "number", "count" (integer >= 0), "string" (then `values` lists the
-- allowed words), "function", "list" (of numbers), "bc" (boundary
-- condition), or "slope" / "rheology" / "rke" for avashear objects;
-- for ava.fit also "names" (a list of distinct words from `values`, which
-- are `what`s: "parameter"), "by_name" (a table keyed by words from
-- `values`, each value of type `item`, "number" or "interval" = {lower,
-- upper}, in `units`[word]) and "data" (checked by avashear/fit.lua).
-- unit is SI ("-" for dimensionless, "" for non-numbers).  default is the
-- value used when the option is absent; the engine's defaults are filled in
-- at the bottom from the engine itself, so help never disagrees with it.
-- range is documentation: the engine checks values.  excludes names the
-- options that this one replaces (production_decay versus alpha and beta).
-- The binding rejects names not listed here, so this file is also the
-- single list of what each function accepts.  Objects have `fields`.

local core = require "avashear.core"

local function opt(name, type, unit, range, doc, extra)
  local o = { name = name, type = type, unit = unit, range = range, doc = doc }
  for k, v in pairs(extra or {}) do o[k] = v end
  return o
end

local REQUIRED = { required = true }

-- The Norem family: every preset takes all of them (a preset only changes
-- the defaults), so each gets its own copy for its own defaults.
local function norem_options()
  return {
    opt("cohesion", "number", "Pa", ">= 0", "a: yield stress independent of pressure"),
    opt("friction", "number", "-", ">= 0", "b: Coulomb friction coefficient"),
    opt("friction_exponent", "number", "-", "> 0", "k: exponent of N in b N^k"),
    opt("viscosity", "number", "Pa s^n", "> 0", "m: viscosity (consistency)"),
    opt("exponent", "number", "-", "> 0", "n: shear-rate exponent (1 Newtonian-like, 2 Bagnold)"),
    opt("production_decay", "number", "1/s", ">= 0",
        "q = beta/(1 - alpha): R shear thinning tau_R = 2 sqrt(m q R) gdot^((n-1)/2); or give alpha and beta",
        { excludes = { "alpha", "beta" } }),
    opt("alpha", "number", "-", "[0, 1)", "fraction of the shear work that produces R",
        { excludes = { "production_decay" } }),
    opt("beta", "number", "1/s", ">= 0", "collisional decay rate of R",
        { excludes = { "production_decay" } }),
  }
end

local function norem(summary, example)
  return { summary = summary, example = example, options = norem_options() }
end

local function problem_options(extra)
  local list = {
    opt("slope", "slope", "", "", "the slope and flow height, made by ava.slope", REQUIRED),
    opt("rheology", "rheology", "", "", "the constitutive law, made by ava.rheology or a preset", REQUIRED),
    opt("rke", "rke", "", "", "the R(z) assumption, made by ava.rke.*; absent: R = 0",
        { default = "ava.rke.none()" }),
    opt("slip", "number", "m/s", "finite", "u0: basal slip velocity u(0)"),
    opt("points", "count", "-", ">= 2", "number of output heights, uniform in z"),
    opt("policy", "string", "", "clip, allow, error",
        "where R would need m' > m: clip (rigid there), allow (flow, report where), error (refuse)",
        { values = { "clip", "allow", "error" } }),
    opt("tolerance", "number", "-", "> 0", "relative tolerance of the quadrature of u(z)"),
  }
  for _, o in ipairs(extra or {}) do list[#list + 1] = o end
  return list
end

-- What ava.fit can free: the engine's names and units (core.fit_parameters),
-- and here only what each one means.
local fit_meaning = {
  friction = "b: Coulomb friction (Norem family)",
  production_decay = "q = beta/(1 - alpha) (Norem family; given as alpha, beta it is fitted as q)",
  viscosity = "m: viscosity (Norem family)",
  cohesion = "a: cohesion (Norem family)",
  rke_level = "R_m (mean) or R0 (base) of ava.rke.exponential, whichever it was given with",
  rke_depth = "z0: penetration depth of ava.rke.exponential",
  slip = "u0: basal slip velocity",
  angle = "phi: slope angle",
}
local fit_names, fit_units = {}, {}
for i, p in ipairs(core.fit_parameters) do
  fit_names[i] = p.name
  fit_units[p.name] = p.unit == "" and "-" or p.unit
end

local function fit_parameter_text()
  local parts = {}
  for i, name in ipairs(fit_names) do
    parts[i] = ("%s [%s] (%s)"):format(name, fit_units[name], fit_meaning[name] or "")
  end
  return table.concat(parts, "; ")
end

local function fit_options()
  local list = {}
  for _, o in ipairs(problem_options()) do
    if o.name ~= "points" then list[#list + 1] = o end   -- the data heights are the points
  end
  local more = {
    opt("data", "data", "m, m/s", "z in [0, h], sigma > 0",
        "measured profile: {z = {...}, u = {...}, sigma = {...}} (lists of one length; sigma optional) "
        .. "or a CSV file path with a header z,u[,sigma] (\"z [m]\" also) and # comments", REQUIRED),
    opt("free", "names", "", "", "the parameters to fit; the result's matrices follow this order",
        { required = true, values = fit_names, what = "parameter" }),
    opt("start", "by_name", "per parameter", "strictly inside bounds",
        "first guess per free parameter, e.g. {friction = 0.3}; default: its value in rheology, rke, slope, slip",
        { item = "number", values = fit_names, units = fit_units, what = "parameter" }),
    opt("bounds", "by_name", "per parameter", "{lower, upper}",
        "bounds per free parameter, e.g. {friction = {0, 1}} (math.huge: none); a change of variable keeps "
        .. "the fit strictly inside, the start must lie inside",
        { item = "interval", values = fit_names, units = fit_units, what = "parameter" }),
    opt("max_iterations", "count", "-", ">= 1", "Levenberg-Marquardt iterations before giving up"),
  }
  for _, o in ipairs(more) do list[#list + 1] = o end
  return list
end

local bc_doc = "{flux = W/m^2} (flux of R into the layer; 0: insulated) or {value = J/m^3}"

local M = {
  slope = {
    summary = "A uniform slope with a flow of height h: S(z) = rho g sin(phi) (h - z), N(z) = rho g cos(phi) (h - z).",
    example = "ava.slope{ angle =, height =, density =, gravity = }",
    options = {
      opt("angle", "number", "deg", "(0, 90)", "phi: slope angle", REQUIRED),
      opt("height", "number", "m", "> 0", "h: flow height, bed-normal", REQUIRED),
      opt("density", "number", "kg/m^3", "> 0", "rho: bulk density of the flowing snow"),
      opt("gravity", "number", "m/s^2", "> 0", "g: gravitational acceleration"),
    },
  },

  rheology = norem("Norem-type law with R shear thinning: S = a + b N^k + m gdot^n - tau_R, tau_R = 2 sqrt(m q R) gdot^((n-1)/2).",
                   "ava.rheology{ cohesion =, friction =, friction_exponent =, viscosity =, exponent =, production_decay = (or alpha =, beta =) }"),
  newtonian = norem("Newtonian fluid: S = m gdot (a = b = q = 0, n = 1).",
                    "ava.newtonian{ viscosity = }"),
  bingham = norem("Bingham plastic: S = a + m gdot, rigid where S < a (b = q = 0, n = 1).",
                  "ava.bingham{ cohesion =, viscosity = }"),
  coulomb_viscous = norem("Coulomb-viscous: S = b N + m gdot, no flow if tan(phi) <= b (a = q = 0, n = 1).",
                          "ava.coulomb_viscous{ friction =, viscosity = }"),
  bagnold = norem("Bagnold (granular collisions): S = b N + m gdot^2 (n = 2).",
                  "ava.bagnold{ viscosity =, friction = }"),
  buser_bartelt = norem("The paper's law: S = b N + (m - m') gdot, m' from R (n = 1).",
                        "ava.buser_bartelt{ friction =, viscosity =, production_decay = }"),

  mu_i = {
    summary = "mu(I) dense granular rheology: S = mu(I) N, mu(I) = mu_s + (mu_2 - mu_s)/(I0/I + 1), I = gdot d / sqrt(N/rho_p).",
    example = "ava.mu_i{ mu_s =, mu_2 =, i0 =, grain_diameter =, particle_density = }",
    options = {
      opt("mu_s", "number", "-", ">= 0", "static friction coefficient"),
      opt("mu_2", "number", "-", "> mu_s", "limiting friction coefficient"),
      opt("i0", "number", "-", "> 0", "I0: inertial number scale"),
      opt("grain_diameter", "number", "m", "> 0", "d: grain diameter"),
      opt("particle_density", "number", "kg/m^3", "> 0", "rho_p: density of the grains"),
    },
  },

  custom_rheology = {
    summary = "A law written in Lua: stress(shear_rate [1/s], normal_stress [Pa], rke [J/m^3]) returns S [Pa], non-decreasing in the shear rate.",
    example = "ava.custom_rheology(function(shear_rate, normal_stress, rke) return stress end) or ava.custom_rheology{ stress =, label =, shear_rate_scale = }",
    options = {
      opt("stress", "function", "", "", "S(gdot, N, R) [Pa]", REQUIRED),
      opt("label", "string", "", "", "name shown when the law is printed"),
      opt("shear_rate_scale", "number", "1/s", "> 0", "first guess of the bracket of the inverse"),
    },
  },

  ["rke.none"] = {
    summary = "No random kinetic energy: R = 0.",
    example = "ava.rke.none()",
    options = {},
  },
  ["rke.constant"] = {
    summary = "R = value everywhere.",
    example = "ava.rke.constant(value) or ava.rke.constant{ value = }",
    options = {
      opt("value", "number", "J/m^3", ">= 0", "R", REQUIRED),
    },
  },
  ["rke.exponential"] = {
    summary = "R = R0 exp(-z/z0) (eq. 49), given R0 or the mean R_m = R0 (z0/h)(1 - exp(-h/z0)) (eq. 51).",
    example = "ava.rke.exponential{ base = | mean =, depth = }",
    options = {
      opt("base", "number", "J/m^3", ">= 0", "R0 = R(0); give base or mean", { excludes = { "mean" } }),
      opt("mean", "number", "J/m^3", ">= 0", "R_m: mean over the flow height; give base or mean", { excludes = { "base" } }),
      opt("depth", "number", "m", "> 0", "z0: penetration depth", REQUIRED),
    },
  },
  ["rke.linear"] = {
    summary = "R varies linearly from base at z = 0 to top at z = h.",
    example = "ava.rke.linear{ base =, top = }",
    options = {
      opt("base", "number", "J/m^3", ">= 0", "R(0)", REQUIRED),
      opt("top", "number", "J/m^3", ">= 0", "R(h)", REQUIRED),
    },
  },
  ["rke.table"] = {
    summary = "R piecewise linear through the points (z[i], value[i]); the table must cover [0, h].",
    example = "ava.rke.table{ z = {...}, value = {...} }",
    options = {
      opt("z", "list", "m", "strictly increasing, >= 2 entries", "heights", REQUIRED),
      opt("value", "list", "J/m^3", ">= 0, as many as z", "R at those heights", REQUIRED),
    },
  },
  ["rke.fn"] = {
    summary = "R(z) from a Lua function of the height z [m], returning J/m^3.",
    example = "ava.rke.fn(function(z) return R end) or ava.rke.fn{ fn =, label = }",
    options = {
      opt("fn", "function", "", "", "R(z) [J/m^3]", REQUIRED),
      opt("label", "string", "", "", "name shown when the assumption is printed"),
    },
  },
  ["rke.balance"] = {
    summary = "Local production-decay balance R = (alpha/beta) S gdot, solved with the rheology; every branch is returned.",
    example = "ava.rke.balance{ alpha =, beta = }",
    options = {
      opt("alpha", "number", "-", "(0, 1)", "fraction of the shear work that produces R", REQUIRED),
      opt("beta", "number", "1/s", "> 0", "collisional decay rate of R", REQUIRED),
    },
  },
  ["rke.diffusive"] = {
    summary = "Steady production, decay and diffusion k_R R'' + alpha S gdot - beta R = 0 (eq. 28), finite differences.",
    example = "ava.rke.diffusive{ alpha =, beta =, diffusivity =, base =, top =, cells = }",
    options = {
      opt("alpha", "number", "-", "(0, 1)", "fraction of the shear work that produces R", REQUIRED),
      opt("beta", "number", "1/s", "> 0", "collisional decay rate of R", REQUIRED),
      opt("diffusivity", "number", "m^2/s", "> 0", "k_R: diffusivity of R", REQUIRED),
      opt("base", "bc", "", "", "condition at z = 0: " .. bc_doc),
      opt("top", "bc", "", "", "condition at z = h: " .. bc_doc),
      opt("cells", "count", "-", ">= 8", "finite-difference cells"),
    },
  },

  solve = {
    summary = "The steady velocity profile u(z); on a self-consistent R (balance) p.branches lists every solution.",
    example = "ava.solve{ slope =, rheology =, rke =, slip =, points =, policy =, tolerance = } -> profile, or nil, message",
    options = problem_options(),
  },
  calibrate_angle = {
    summary = "The slope angle in (0, 90) deg whose profile has the given mean velocity (the slope's own angle is ignored).",
    example = "ava.calibrate_angle{ slope =, rheology =, rke =, mean_velocity =, ... } -> angle [deg], profile, or nil, message",
    options = problem_options {
      opt("mean_velocity", "number", "m/s", "> 0", "U_m to reproduce", REQUIRED),
      opt("angle_tolerance", "number", "deg", "> 0", "tolerance of the root find", { default = 1e-10 }),
    },
  },

  fit = {
    summary = "Least-squares fit of some parameters to a measured profile u(z): Levenberg-Marquardt (GSL), the model being the steady solver at the data heights.",
    example = "ava.fit{ data = { z =, u =, sigma = } or \"profile.csv\", slope =, rheology =, rke =, free = { \"friction\", \"production_decay\" }, start =, bounds = } -> fit (help \"Fit\"), or nil, message, last iterate",
    options = fit_options(),
    returns = "a Fit (help \"Fit\"); misuse raises; no convergence returns nil, a message and the last iterate (a Fit with converged = false)",
    see = "free parameters: " .. fit_parameter_text(),
  },

  type = {
    summary = "The kind of an avashear object: \"slope\", \"rheology\", \"rke\", \"profile\", \"column\", or nil.",
    example = "ava.type(value)",
    options = {},
  },

  ["Profile:at"] = {
    summary = "Velocity u(z) [m/s] at height z [m] in [0, h], cubic Hermite interpolation with the shear rates.",
    example = "p:at(z)",
    options = {},
  },
  ["Profile:write_csv"] = {
    summary = "Writes the arrays as CSV with units in the header (to a temporary file, then renamed into place).",
    example = "p:write_csv(path) -> true, or nil, message",
    options = {},
  },
  ["Profile:summary"] = {
    summary = "Every scalar result with its unit, one per line, as a string.",
    example = "p:summary()",
    options = {},
  },
  ["Object:options"] = {
    summary = "The options that rebuild a slope, rheology or R assumption: ava[obj.kind](obj:options()), or ava.rke[...] for R.",
    example = "obj:options()",
    options = {},
  },
  ["Object:with"] = {
    summary = "A copy of a slope, rheology or R assumption with some options changed.",
    example = "obj:with{ name = value, ... }",
    options = {},
  },
}

local function field(name, unit, doc) return { name = name, unit = unit, doc = doc } end

M.Profile = {
  summary = "A solved steady profile: scalars, arrays (1-based, z_i = h (i-1)/(points-1)), p.problem (the solve options that reproduce it), p.branches.",
  example = "p.mean_velocity, p.u[i], p:at(z), p:write_csv(path), p:summary()",
  options = {},
  fields = {
    field("mean_velocity", "m/s", "U_m = (1/h) int u dz (eq. 50)"),
    field("surface_velocity", "m/s", "u(h)"),
    field("mean_rke", "J/m^3", "R_m = (1/h) int R dz (eq. 51)"),
    field("basal_shear_rate", "1/s", "gdot(0)"),
    field("plug_thickness", "m", "extent of gdot = 0 below the free surface"),
    field("dissipation", "W/m^2", "int S gdot dz"),
    field("dissipation_viscous", "W/m^2", "int Phi_v dz (eq. 33)"),
    field("dissipation_yield", "W/m^2", "int Phi_n dz (eq. 34)"),
    field("dissipation_random", "W/m^2", "int Phi_r dz (eq. 35)"),
    field("gravity_work", "W/m^2", "int rho g sin(phi) u dz"),
    field("basal_work", "W/m^2", "S(0) u0"),
    field("surface_factor", "-", "u(h)/U_m"),
    field("shear_factor", "-", "gdot(0) h/U_m"),
    field("momentum_factor", "-", "int u^2 dz/(h U_m^2) (Boussinesq)"),
    field("overthin_thickness", "m", "extent where m' > m (policy allow)"),
    field("overthin_from", "m", "lowest height with m' > m (NaN if none)"),
    field("overthin_to", "m", "highest height with m' > m (NaN if none)"),
    field("rke_top_outflow", "W/m^2", "flux of R out through z = h (diffusive R)"),
    field("branch", "-", "which solution of a self-consistent R, 1-based as p.branches"),
    field("evaluations", "-", "local inversions used by the quadrature"),
    field("panels", "-", "accepted quadrature panels"),
    field("unresolved", "-", "panels that hit the depth limit (0 when converged)"),
    field("points", "-", "number of entries in each array"),
  },
  arrays = {
    field("z", "m", "height above the bed"),
    field("u", "m/s", "velocity"),
    field("shear_rate", "1/s", "gdot = du/dz"),
    field("rke", "J/m^3", "random kinetic energy R"),
    field("stress", "Pa", "shear stress S"),
    field("normal_stress", "Pa", "normal stress N"),
    field("mprime", "Pa s^n", "m' (eq. 36)"),
    field("state", "", "\"rigid\", \"sheared\" or \"overthin\" (m' > m, policy allow)"),
  },
}

M.Fit = {
  summary = "A least-squares fit from ava.fit: values and standard errors by parameter name, matrices in the order of free, the fitted profile.",
  example = "f.values.friction, f.errors.friction, f.goodness_of_fit, f.correlation[1][2], f.profile, print(f)",
  options = {},
  fields = {
    field("free", "", "names of the fitted parameters, in the order of the matrices"),
    field("values", "per parameter", "fitted values by name"),
    field("errors", "per parameter", "standard errors by name: from sigma when given, else scaled by reduced_chi2"),
    field("units", "", "unit of each parameter by name (\"\" for none)"),
    field("goodness_of_fit", "-", "R^2 = 1 - sum (u_i - f_i)^2 / sum (u_i - mean u)^2, the unweighted coefficient of determination, as the paper's Table 1"),
    field("chi2", "-", "sum of squared residuals, divided by sigma^2 when sigma is given ([m^2/s^2] otherwise)"),
    field("reduced_chi2", "-", "chi2 / (points - number of free parameters)"),
    field("covariance", "per parameter", "covariance matrix, 1-based, in the order of free"),
    field("correlation", "-", "correlation matrix, 1-based, in the order of free"),
    field("residuals", "m/s", "data minus model at each data point"),
    field("fitted", "m/s", "the model at the data heights"),
    field("data", "m, m/s", "the data fitted: z, u, sigma (if given), file (if read from CSV)"),
    field("profile", "", "the fitted profile, ava.solve(f.problem) (nil if that failed: see f.profile_error)"),
    field("problem", "", "solve options with the fitted slope, rheology, rke and slip"),
    field("iterations", "-", "Levenberg-Marquardt iterations"),
    field("evaluations", "-", "profile solves"),
    field("converged", "", "true when a tolerance was met"),
    field("identifiable", "", "false when the Jacobian is rank-deficient (the data cannot tell the parameters apart)"),
    field("rcond", "-", "reciprocal condition number of the column-scaled Jacobian"),
    field("warning", "", "rank deficiency or a correlation above 0.99, naming the parameters; nil if neither"),
    field("message", "", "how the iteration ended"),
    field("points", "-", "number of data points"),
    field("weighted", "", "true when sigma was given"),
  },
}

-- ava.column and its run (help "column", help "Column").
local heat_bc_doc = "{flux = W/m^2} (heat flux into the layer; 0: insulated) or {value = K} (temperature rise)"
local policy_doc = "where R would need m' > m: clip (rigid there), allow (flow, report where), error (refuse)"

M.column = {
  summary = "The time-dependent column of fixed depth (physics.md 5): rho du/dt = dS/dz + rho g sin(phi), "
            .. "dR/dt = k_R R'' + alpha S gdot - beta R (eq. 28), heat by eq. 29; backward Euler with adaptive "
            .. "steps and exactly rigid zones.  Returns a run (help \"Column\") with time series, snapshots and "
            .. "the energy budget of eq. 19.",
  example = "ava.column{ slope =, rheology =, alpha =, beta =, diffusivity =, duration =, output_every =, "
            .. "initial = { u = profile | function(z) | number, rke = R | function(z) | number } } -> run, "
            .. "or nil, message, partial run",
  options = {
    opt("slope", "slope", "", "", "the slope, the (fixed) flow height and the density", REQUIRED),
    opt("rheology", "rheology", "", "", "the constitutive law, with R taken from the evolving field", REQUIRED),
    opt("alpha", "number", "-", "[0, 1)",
        "share of the shear work S gdot that produces R; with a law that thins by R, beta/(1 - alpha) must "
        .. "equal its production_decay q: give one of alpha, beta and the other follows (neither: the law's "
        .. "own alpha, beta); a law with q = 0 leaves R passive", { default = "from the law, else 0" }),
    opt("beta", "number", "1/s", ">= 0 (<= q)", "decay rate of R; 1/beta is the lifetime of the random energy",
        { default = "from the law, else 0" }),
    opt("diffusivity", "number", "m^2/s", ">= 0", "k_R: diffusivity of R"),
    opt("conductivity", "number", "W/(m K)", ">= 0", "k_T: heat conductivity"),
    opt("heat_capacity", "number", "J/(kg K)", "> 0", "c: specific heat, Phi = rho c T"),
    opt("cells", "count", "-", "[4, 1000000]",
        "M: velocities at the M + 1 nodes, S, gdot, R and T at the M cell centres"),
    opt("duration", "number", "s", "> 0", "simulated time", REQUIRED),
    opt("output_every", "number", "s", "> 0", "interval of the samples (time series and snapshots)",
        { default = "duration/100" }),
    opt("tolerance", "number", "-", "(0, 1)", "local error of a step relative to the velocity scale"),
    opt("max_step", "number", "s", "> 0", "largest time step (the step control watches the velocity only)",
        { default = "output_every" }),
    opt("max_steps", "count", "-", ">= 1", "accepted and rejected steps before giving up"),
    opt("slip", "number", "m/s", "finite", "u0: prescribed basal velocity u(0); or give basal",
        { excludes = { "basal" } }),
    opt("basal", "fields", "", "",
        "basal friction law instead of a fixed u(0): {friction = mu_b [-] (default 0), viscosity = k_b [Pa s/m] "
        .. "(required)}, S(0) = mu_b N(0) + k_b u(0), no sliding below the yield",
        { excludes = { "slip" }, fields = {
          opt("friction", "number", "-", ">= 0", "mu_b: basal Coulomb friction", { default = 0 }),
          opt("viscosity", "number", "Pa s/m", "> 0", "k_b: basal viscous drag", REQUIRED),
        } }),
    opt("rke_base", "bc", "", "", "R at z = 0: " .. bc_doc, { default = "{flux = 0}" }),
    opt("rke_top", "bc", "", "", "R at z = h: " .. bc_doc .. "; what leaves is counted in rke_top_outflow",
        { default = "{flux = 0}" }),
    opt("heat_base", "heat_bc", "", "", "heat at z = 0: " .. heat_bc_doc, { default = "{flux = 0}" }),
    opt("heat_top", "heat_bc", "", "", "heat at z = h: " .. heat_bc_doc, { default = "{flux = 0}" }),
    opt("policy", "string", "", "clip, allow, error", policy_doc, { values = { "clip", "allow", "error" } }),
    opt("initial", "fields", "", "",
        "initial state {u =, rke =}: u a profile (ava.solve, its u at the nodes), a function(z) [m/s] or a "
        .. "number; rke an R assumption (ava.rke.*, at the cell centres; balance and diffusive are solved for "
        .. "the steady profile), a function(z) [J/m^3] or a number; absent: rest, and R = 0 (the profile's "
        .. "own R when u is a profile)",
        { default = "rest, R = 0", fields = {
          opt("u", "either", "m/s", "", "initial velocity", { types = { "profile", "function", "number" } }),
          opt("rke", "either", "J/m^3", ">= 0", "initial R", { types = { "rke", "function", "number" } }),
        } }),
    opt("progress", "either", "", "",
        "true: a progress line on stderr while it is a terminal (never otherwise); false: none; "
        .. "function(t [s], duration [s]) called after every sample instead",
        { types = { "boolean", "function" }, default = true }),
  },
  returns = "a Column run (help \"Column\"); misuse raises; a numerical failure returns nil, a message and "
            .. "the partial run (status \"failed\"); Ctrl-C in the host returns the partial run (status "
            .. "\"interrupted\")",
}

M.Column = {
  summary = "A run of ava.column: time series (1-based lists, one entry per sample), snapshots of the "
            .. "profiles, counters, run.problem (the options that rebuild it).",
  example = "run.time, run.mean_rke, run.series.residual, run:snapshot(k), run:snapshots(), run:at_time(t), "
            .. "run:summary(), run:write_csv(path), ava.plot.sequence{ run }",
  options = {},
  fields = {
    field("status", "", "\"done\", \"interrupted\" (Ctrl-C: the samples up to then) or \"failed\""),
    field("samples", "-", "number of samples (every output_every, and at the end)"),
    field("steps", "-", "accepted time steps"),
    field("rejected", "-", "rejected time steps"),
    field("newton_iterations", "-", "Newton iterations of the implicit steps"),
    field("stopped_at", "s", "time from which u = 0 everywhere; nil if the layer is not at rest at the end"),
    field("cells", "-", "M, the cells of the grid"),
    field("nodes", "-", "M + 1, the velocity nodes"),
    field("height", "m", "h, the flow height"),
    field("duration", "s", "the duration asked for"),
    field("end_time", "s", "time of the last sample"),
    field("z_nodes", "m", "heights of the velocity nodes z_j = j h/M"),
    field("z_centres", "m", "heights of the cell centres (R, T, S, gdot)"),
    field("series", "", "every time series below by name (the same lists as run.<name>)"),
    field("problem", "", "the resolved options: ava.column(run.problem) runs it again"),
  },
  arrays = {
    field("time", "s", "t of the sample"),
    field("mean_velocity", "m/s", "U_m = (1/h) int u dz (eq. 50)"),
    field("surface_velocity", "m/s", "u(h)"),
    field("basal_velocity", "m/s", "u(0)"),
    field("mean_rke", "J/m^3", "R_m = (1/h) int R dz (eq. 51)"),
    field("plug_thickness", "m", "rigid layer below the free surface"),
    field("penetration_depth", "m", "z0 with R_m/R(0) = (z0/h)(1 - exp(-h/z0)) (eq. 51); inf if R does not fall, 0 if R(0) = 0"),
    field("kinetic", "J/m^2", "K = int rho u^2/2 dz"),
    field("random", "J/m^2", "int R dz"),
    field("heat", "J/m^2", "int Phi dz, Phi = rho c T the heat gained"),
    field("gravity_work", "J/m^2", "int_0^t int rho g sin(phi) u dz dt"),
    field("basal_work", "J/m^2", "int_0^t S(0) u(0) dt, the work done against the base"),
    field("rke_inflow", "J/m^2", "int_0^t (flux of R in at the base and the top) dt; outflow counts negative"),
    field("rke_top_outflow", "J/m^2", "int_0^t (flux of R out through z = h) dt (the paper's link to the powder cloud)"),
    field("heat_inflow", "J/m^2", "int_0^t (heat flux in) dt"),
    field("residual", "J/m^2", "eq. 19: K + R + Phi - (K0 + R0 + Phi0) - (gravity_work - basal_work + rke_inflow + heat_inflow)"),
  },
}

M["Column:snapshot"] = {
  summary = "Sample k (1-based; negative counts from the end) as a table that ava.plot draws: u at the nodes z, "
            .. "the cell quantities at z_centres, and the sample's time-series values.",
  example = "run:snapshot(k) -> { time =, z =, u =, z_centres =, rke =, shear_rate =, stress =, temperature =, mean_velocity =, ... }",
  options = {},
  fields = {
    field("index", "-", "k"),
    field("time", "s", "t of the sample"),
    field("z", "m", "the node heights (M + 1), where u is"),
    field("u", "m/s", "velocity at the nodes"),
    field("z_centres", "m", "the cell centres (M), where the cell quantities are"),
    field("rke", "J/m^3", "R at the centres"),
    field("shear_rate", "1/s", "gdot at the centres"),
    field("stress", "Pa", "S at the centres"),
    field("temperature", "K", "T rise at the centres"),
    field("height", "m", "h"),
    field("mean_velocity", "m/s", "and every other time series of run.series, at this sample"),
  },
}
M["Column:snapshots"] = {
  summary = "Every sample as a snapshot (see Column:snapshot), in time order.",
  example = "run:snapshots()",
  options = {},
}
M["Column:at_time"] = {
  summary = "The snapshot of the sample nearest to time t [s] (the earlier one on a tie); t must lie in the run.",
  example = "run:at_time(t)",
  options = {},
}
M["Column:summary"] = {
  summary = "What the run did, with units, one item per line: counters, first and last values, the largest eq. 19 residual.",
  example = "print(run:summary())",
  options = {},
}
M["Column:write_csv"] = {
  summary = "Writes the time series as CSV, one row per sample, units in the header (to a temporary file, then renamed into place).",
  example = "run:write_csv(path) -> true, or nil, message",
  options = {},
}

-- The engine's defaults, where it has them (NaN, unset, stays absent).
for name, spec in pairs(M) do
  local d = core.defaults(name)
  if d then
    for _, o in ipairs(spec.options) do
      if d[o.name] ~= nil then o.default = d[o.name] end
    end
  end
end

return M
