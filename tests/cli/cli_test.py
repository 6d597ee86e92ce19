#!/usr/bin/env python3
"""avashear host program tests: runs bin/avashear through pipes and a pty.

usage: cli_test.py AVASHEAR CASE   (run one case; ctest runs each)
       cli_test.py AVASHEAR --all  (run every case)
       cli_test.py --list          (the case names, for CMake)

Only the standard library, so the suite needs nothing beyond python3.
"""

import os
import pty
import re
import select
import shutil
import signal
import subprocess
import sys
import tempfile
import time

EXE = None      # path of bin/avashear, from the command line
TMP = None      # a scratch folder per run, also HOME (history file)
HERE = os.path.dirname(os.path.abspath(__file__))


class Failure(Exception):
    pass


def check(cond, what, *details):
    if not cond:
        raise Failure(what + "".join("\n--- " + str(d) for d in details))


def env(**extra):
    """The environment of a run: no Lua variables of the caller's, HOME in
    the scratch folder, plus extra (None removes a variable)."""
    e = {k: v for k, v in os.environ.items()
         if not k.startswith(("LUA_", "AVASHEAR_"))}
    e["HOME"] = TMP
    e["LC_ALL"] = "C"
    for k, v in extra.items():
        if v is None:
            e.pop(k, None)
        else:
            e[k] = v
    return e


def run(*args, stdin="", environ=None, timeout=60):
    """Runs avashear ARGS with stdin from a pipe; returns (rc, out, err)."""
    p = subprocess.run([EXE, *args], input=stdin, capture_output=True,
                       text=True, env=environ or env(), timeout=timeout,
                       cwd=TMP)
    return p.returncode, p.stdout, p.stderr


def lua_string(text):
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def script(name, text):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def interrupt(args, stdin=None, wait_for=None, delay=0.5, timeout=60):
    """Starts avashear ARGS, waits until stdout shows wait_for (or for
    delay), sends SIGINT and returns (rc, out, err) once it exits.  stdin,
    if given, is written and then closed after the signal."""
    p = subprocess.Popen([EXE, *args], stdin=subprocess.PIPE,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         env=env(), cwd=TMP)
    out = b""
    if stdin is not None:
        p.stdin.write(stdin.encode())
        p.stdin.flush()
    if wait_for is not None:  # print flushes each line, so this is prompt
        deadline = time.time() + timeout
        while wait_for.encode() not in out:
            check(time.time() < deadline, "timed out waiting for "
                  + repr(wait_for), out)
            ready, _, _ = select.select([p.stdout], [], [], 1)
            if ready:
                chunk = os.read(p.stdout.fileno(), 4096)
                check(chunk, "avashear exited before " + repr(wait_for), out)
                out += chunk
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    sent = time.time()
    try:  # communicate closes stdin
        rest, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.kill()
        raise Failure("avashear did not stop after SIGINT")
    interrupt.seconds = time.time() - sent  # how long it took to stop
    return p.returncode, (out + rest).decode(), err.decode()


# A problem that the engine solves, with the names of the API.
SOLVE = ("ava.solve{ slope = ava.slope{ angle = 18, height = 2.4 }, "
         "rheology = ava.rheology{ cohesion = 0, friction = 0.2554, "
         "viscosity = 200, exponent = 1, production_decay = 1.0737 }, "
         "rke = ava.rke.exponential{ mean = 700, depth = 0.24 } }")


# ------------------------------------------------------------------------
# Options and script running
# ------------------------------------------------------------------------

def t_version():
    for opt in ("-v", "--version"):
        rc, out, err = run(opt)
        check(rc == 0, opt + ": exit code %d" % rc, err)
        check(re.fullmatch(r"avashear \d+\.\d+\.\d+ with Lua 5\.4\.\d+ .*\n",
                           out), opt + ": version line", out)
    # the same number as the engine reports to Lua
    rc, out, err = run("-v", "-e", 'print(require"avashear" ~= nil)')
    check(rc == 0 and out.endswith("\ntrue\n"), "-v then -e", out, err)


def t_help_option():
    for opt in ("-h", "--help"):
        rc, out, err = run(opt)
        check(rc == 0, opt + ": exit code %d" % rc, err)
        check(out.startswith("usage: avashear [options] [script [args]]\n"),
              opt + ": usage line", out)
        for word in ("-e stat", "-i ", "AVASHEAR_LUA_PATH", "help(ava.solve)",
                     "Exit status: 0 success, 1 error", "130 interrupted"):
            check(word in out, opt + ": mentions " + word, out)


def t_bad_usage():
    for args, msg in ((["-x"], "unrecognized option '-x'"),
                      (["--sandboxx"], "unrecognized option '--sandboxx'"),
                      (["-e"], "'-e' needs an argument"),
                      (["-l"], "'-l' needs an argument"),
                      (["-vx"], "unrecognized option '-vx'")):
        rc, out, err = run(*args)
        check(rc == 2, "%s: exit code %d, not 2" % (args, rc), err)
        check(err.startswith("avashear: " + msg + "\n"), "%s message" % args,
              err)
        check(out == "", "%s: nothing on stdout" % args, out)


def t_script_args():
    path = script("args.lua",
                  'print(#arg, arg[0], arg[1], arg[2], arg[3])\n'
                  'print(select("#", ...), ...)\n'
                  'print(arg[-1], arg[-2], arg[-3] == EXE, arg[-4])\n')
    rc, out, err = run("-e", "EXE = " + lua_string(EXE), path, "one",
                       "two words")
    check(rc == 0, "exit code %d" % rc, err)
    check(out == "2\t%s\tone\ttwo words\tnil\n"
                 "2\tone\ttwo words\n"
                 "EXE = %s\t-e\ttrue\tnil\n" % (path, lua_string(EXE)),
          "arg table", out)
    rc, out, err = run("-e", "print(arg[-2], arg[-3] == arg[-3], arg[1]) "
                       "os.exit(true)", path)
    check(rc == 0 and out == "-e\ttrue\tnil\n", "-e sees arg too", out, err)


def t_script_stdin():
    code = 'print("stdin", arg[0], ...)\n'
    rc, out, err = run("-", "a", "b", stdin=code)
    check(rc == 0 and out == "stdin\t-\ta\tb\n", "- runs stdin", out, err)
    script("-", code)  # a file named "-", in the working folder
    rc, out, err = run("--", "-", "c")
    check(rc == 0 and out == "stdin\t-\tc\n", "-- then a file named -",
          out, err)


def t_script_error():
    path = script("bad.lua", "local function f()\n"
                             "  error('bad thing')\nend\nf()\n")
    rc, out, err = run(path)
    check(rc == 1, "exit code %d, not 1" % rc, err)
    check(err.startswith("avashear: %s:2: bad thing\nstack traceback:\n"
                         % path), "message and traceback", err)
    check("in local 'f'" in err and "%s:4: in main chunk" % path in err,
          "traceback names the frames", err)
    rc, out, err = run(script("syntax.lua", "x = = 1\n"))
    check(rc == 1 and re.match(r"avashear: .*syntax\.lua:1: unexpected "
                               r"symbol near '='\n", err),
          "syntax error", rc, err)
    rc, out, err = run(os.path.join(TMP, "missing.lua"))
    check(rc == 1 and "cannot open" in err and "missing.lua" in err,
          "missing script", rc, err)
    rc, out, err = run(script("obj.lua", "error(setmetatable({}, "
                              "{__tostring = function() return 'obj!' end}))"))
    check(rc == 1 and err == "avashear: obj!\n", "error object", rc, err)
    rc, out, err = run(script("exit.lua", "print('bye') os.exit(7)"))
    check(rc == 7 and out == "bye\n", "os.exit keeps its code", rc, out)


def t_exec():
    rc, out, err = run("-e", "print(1 + 1)", "-e", "print(ava ~= nil, "
                       "type(help))")
    check(rc == 0 and out == "2\ntrue\tfunction\n", "-e twice", out, err)
    rc, out, err = run("-e", "error('no')", "-e", "print('not run')")
    check(rc == 1 and out == "" and
          err.startswith("avashear: (command line):1: no\n"),
          "-e error stops", rc, out, err)
    rc, out, err = run("-estr = 'glued'", "-e", "print(str)")
    check(rc == 0 and out == "glued\n", "-eSTAT", out, err)
    rc, out, err = run("-l", "S=string", "-e", "print(S.rep('ab', 2))")
    check(rc == 0 and out == "abab\n", "-l g=mod", out, err)
    rc, out, err = run("-W", "-e", "warn('careful')")
    check(rc == 0 and err == "Lua warning: careful\n", "-W", out, err)


def t_interactive_after():
    path = script("setx.lua", "x = 41\n")
    rc, out, err = run("-i", path, stdin="x + 1\n")
    check(rc == 0 and out == "42\n", "-i: REPL after the script", out, err)
    rc, out, err = run("-e", "y = 'from -e'", "-i", stdin="y\n")
    check(rc == 0 and out == "from -e\n", "-e then -i", out, err)


def t_module_paths():
    rc, out, err = run("-e", 'local ava = require "avashear" '
                       'print(package.preload["avashear.core"] ~= nil, '
                       'package.loaded["avashear.core"] ~= nil, ava == _G.ava)')
    check(rc == 0 and out == "true\ttrue\ttrue\n",
          "the engine is preloaded, require gives the same module", out, err)
    # AVASHEAR_LUA_PATH comes first; -E ignores it.
    shadow = os.path.join(TMP, "shadow", "avashear")
    os.makedirs(shadow, exist_ok=True)
    with open(os.path.join(shadow, "extra.lua"), "w") as f:
        f.write("return 'shadowed'\n")
    e = env(AVASHEAR_LUA_PATH=os.path.dirname(shadow) + ";" + LUA_DIR)
    p = subprocess.run([EXE, "-e", 'print((require "avashear.extra"))'],
                       capture_output=True, text=True, env=e)
    check(p.returncode == 0 and p.stdout == "shadowed\n",
          "AVASHEAR_LUA_PATH", p.stdout, p.stderr)
    p = subprocess.run([EXE, "-E", "-e", 'print(pcall(require, '
                        '"avashear.extra"))'],
                       capture_output=True, text=True, env=e)
    check(p.returncode == 0 and p.stdout.startswith("false\t"),
          "-E ignores AVASHEAR_LUA_PATH", p.stdout, p.stderr)


# ------------------------------------------------------------------------
# The REPL through pipes
# ------------------------------------------------------------------------

def t_repl_expressions():
    rc, out, err = run(stdin="1 + 1\n'a', nil, 3\nx = 5\nx\n= x * 2\n"
                             "setmetatable({}, {__tostring = function() "
                             "return 'shown' end})\nprint()\n")
    check(rc == 0 and err == "", "exit code and stderr", rc, err)
    check(out == "2\na\tnil\t3\n5\n10\nshown\n\n", "printed values", out)


def t_repl_multiline():
    rc, out, err = run(stdin="function f(a)\n"
                             "  return a * 2\n"
                             "end\n"
                             "print(f(21))\n"
                             "for i = 1, 3 do\n"
                             "  io.write(i, ' ')\n"
                             "end print()\n"
                             "t = {\n1,\n2 }\n#t\n"
                             "s = [[a\nb]]\ns\n")
    check(rc == 0 and err == "", "exit code and stderr", rc, err)
    check(out == "42\n1 2 3 \n2\na\nb\n", "multi-line chunks", out)


def t_repl_error_goes_on():
    rc, out, err = run(stdin="error('boom')\nprint('after')\n"
                             "x = = 1\nprint('after syntax')\n"
                             "nil + 1\n'still here'\n")
    check(rc == 0, "the REPL exits 0", rc, err)
    check(out == "after\nafter syntax\nstill here\n", "later lines ran", out)
    check(err.startswith("stdin:1: boom\nstack traceback:\n"),
          "error with traceback, no program name", err)
    check("stdin:1: unexpected symbol near '='" in err, "syntax error", err)
    check("attempt to perform arithmetic on a nil value" in err,
          "runtime error", err)


def t_repl_eof_inside_chunk():
    rc, out, err = run(stdin="print('first')\nif true then\n  print(1)\n")
    check(rc == 0 and out == "first\n", "first line ran", rc, out)
    check(re.search(r"'end' expected .*near <eof>", err),
          "an unfinished chunk at end of input is reported", err)


# ------------------------------------------------------------------------
# help() and completion
# ------------------------------------------------------------------------

# lua/ of the source tree: from ctest, else beside tests/.
LUA_DIR = os.environ.get("AVA_TEST_LUA_DIR") or \
    os.path.join(os.path.dirname(os.path.dirname(HERE)), "lua")

FIXTURE_OPTIONS = """return {
  solve = { summary = "Steady profile u(z).",
    example = "ava.solve{ slope =, points =, policy = }",
    options = {
      { name = "slope", doc = "an ava.slope" },
      { name = "points", default = 201, range = {2, 100000}, doc = "output points" },
      { name = "policy", type = "string", default = "clip",
        values = {"clip", "error", "allow"}, doc = "where m' > m" },
      { name = "rke", type = "rke", default = "ava.rke.none()", doc = "R(z)" },
    } },
  Profile = { summary = "A solved profile.", example = "p.mean_velocity",
    options = {},
    fields = { { name = "mean_velocity", unit = "m/s", doc = "U_m" },
               { name = "points", unit = "-", doc = "entries" } } },
  ["Object:with"] = { summary = "A changed copy.", options = {} },
  ["rke.exponential"] = { summary = "R(z) = R0 exp(-z/z0).",
    options = {
      { name = "mean", unit = "J/m^3", range = "> 0", doc = "mean R", required = true },
      { name = "depth", unit = "m", default = 0.24, range = "(0, h]", doc = "z0" },
    } },
}
"""


def fixture_env():
    """The real modules, but avashear.options from a fixture first."""
    folder = os.path.join(TMP, "fixture", "avashear")
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "options.lua"), "w") as f:
        f.write(FIXTURE_OPTIONS)
    return env(AVASHEAR_LUA_PATH=os.path.dirname(folder) + ";" + LUA_DIR)


def t_help_fixture():
    rc, out, err = run(stdin='help(ava.solve)\nhelp "rke.exponential"\n'
                             'help "ava.solve{"\nhelp "sovle"\nhelp(print)\n'
                             'help "Profile"\nhelp "Slope:with"\n',
                       environ=fixture_env())
    check(rc == 0 and err == "", "exit code and stderr", rc, err)
    solve = ("ava.solve: Steady profile u(z).\n"
             "  ava.solve{ slope =, points =, policy = }\n"
             "  option  unit  default         range             meaning\n"
             "  slope                                           an ava.slope\n"
             "  points        201             [2, 100000]       output points\n"
             "  policy        \"clip\"          clip|error|allow  where m' > m\n"
             "  rke           ava.rke.none()                    R(z)\n")
    rke = ("ava.rke.exponential: R(z) = R0 exp(-z/z0).\n"
           "  option  unit   default   range   meaning\n"
           "  mean    J/m^3  required  > 0     mean R\n"
           "  depth   m      0.24      (0, h]  z0\n")
    profile = ("Profile: A solved profile.\n"
               "  p.mean_velocity\n"
               "  field          unit  meaning\n"
               "  mean_velocity  m/s   U_m\n"
               "  points         -     entries\n")
    check(out == solve + rke + solve +
          "help: no function 'sovle' in avashear; did you mean \"solve\"?\n"
          "help: print is a Lua function, not avashear's; see the Lua manual\n"
          + profile + "Slope:with: A changed copy.\n",
          "help text", out)
    rc, out, err = run(stdin="help()\n", environ=fixture_env())
    check(out.startswith('avashear (help "name" or help(ava.name) shows '
                         'one):\n'), "help() title", out)
    check(out.endswith("\n  Object:with           A changed copy.\n"
                       "  Profile               A solved profile.\n"),
          "types and methods come last", out)
    check(re.search(r"\n  ava\.solve +Steady profile u\(z\)\.\n", out) and
          re.search(r"\n  ava\.rke\.exponential +R\(z\) = R0", out),
          "help() lists the functions with summaries", out)


def t_help_units():
    """Every documented function of the real options file shows each
    option with its unit and default in help."""
    code = r"""
local opts = require "avashear.options"
local help = require "avashear.help"
local n = 0
for name, entry in pairs(opts) do
  local text = help.text(name)
  local shown = name:match("^%u") and name or "ava." .. name
  assert(text:find(shown .. ": ", 1, true) == 1, text)
  for _, o in ipairs(entry.options or {}) do
    local line = text:match("\n  (" .. o.name:gsub("%p", "%%%0") .. "  [^\n]*)")
    assert(line, "no line for option " .. o.name .. " in\n" .. text)
    if o.unit and o.unit ~= "" then
      assert(line:find(o.unit, 1, true), "no unit on " .. line)
    end
    if type(o.default) == "number" then
      assert(line:find(string.format("%.14g", o.default), 1, true)
             or line:find(tostring(o.default), 1, true), "no default on " .. line)
    end
    n = n + 1
  end
end
print("options checked", n > 0)
"""
    rc, out, err = run("-e", code)
    check(rc == 0 and out == "options checked\ttrue\n",
          "help shows every option with unit and default", out, err)
    rc, out, err = run(stdin='help "slope"\n')
    check(rc == 0 and re.search(r"\n  angle +deg", out),
          "help \"slope\": angle in degrees", out, err)
    rc, out, err = run(stdin="p = " + SOLVE + "\nhelp(p)\nhelp(p.at)\n")
    check(rc == 0 and re.search(r"\n  mean_velocity +m/s ", out)
          and re.search(r"\n  methods: .*\bat\b", out)
          and "\nProfile:at: " in out,
          "help on a profile and its method", out, err)


def complete(word, setup="x = 1"):
    rc, out, err = run("-e", setup, "--complete", word)
    check(rc == 0 and err == "", "--complete " + word, rc, err)
    return out.splitlines()


def t_complete():
    check(complete("ava.so") == ["ava.solve"], "ava.so", complete("ava.so"))
    check("ava.rke.exponential" in complete("ava.rke.ex"), "ava.rke.ex")
    check(complete("pri") == ["print"], "a global", complete("pri"))
    check(complete("whi") == ["while"], "a keyword", complete("whi"))
    check(complete("s:up", "s = 'x'") == ["s:upper"], "string methods")
    obj = ("p = setmetatable({}, {__index = setmetatable("
           "{mean_velocity = 1, at = print}, {__index = {mean_rke = 2}})})")
    check(complete("p.mean_", obj) == ["p.mean_rke", "p.mean_velocity"],
          "fields through __index tables", complete("p.mean_", obj))
    check(complete("p:", obj) == ["p:at"], "methods with ':'",
          complete("p:", obj))
    check(complete('help "rke.ex') == ["rke.exponential"] and
          complete("help('so") == ["solve"], "names after help \"",
          complete('help "rke.ex'))
    check(complete("x = ava.so") == ["ava.solve"] and
          complete("f(a,ava.so") == ["ava.solve"], "the word ends the line")
    check(complete("nosuch.x") == [] and complete("a-b.c") == [],
          "nothing for unknown or odd words")


def t_complete_objects():
    """Objects of the binding complete their fields and methods."""
    setup = "p = " + SOLVE
    fields = complete("p.mean_", setup)
    check("p.mean_velocity" in fields and "p.mean_rke" in fields,
          "profile fields", fields)
    methods = complete("p:", setup)
    check("p:summary" in methods and "p:at" in methods, "profile methods",
          methods)


# ------------------------------------------------------------------------
# Ctrl-C
# ------------------------------------------------------------------------

def t_interrupt_exec():
    rc, out, err = interrupt(["-e", "print('looping') while true do end"],
                             wait_for="looping")
    check(rc == 130, "exit code %d, not 130" % rc, err)
    check(err.startswith("avashear: interrupted!\nstack traceback:\n"),
          "message", err)


def t_interrupt_script():
    path = script("loop.lua", "print('started')\nlocal i = 0\n"
                              "while true do i = i + 1 end\n")
    rc, out, err = interrupt([path], wait_for="started")
    check(rc == 130 and out == "started\n", "exit code %d" % rc, out, err)
    check(err.startswith("avashear: interrupted!\n"), "message", err)


def t_interrupt_repl():
    rc, out, err = interrupt([], stdin="print('before')\nwhile true do end\n"
                                       "print('after')\n", wait_for="before")
    check(rc == 0, "the REPL goes on and exits 0", rc, err)
    check(out == "before\nafter\n", "the line after the loop ran", out)
    check(err.startswith("interrupted!\nstack traceback:\n"), "message", err)


def t_interrupt_solver():
    """A long sweep of engine calls stops, and the REPL goes on."""
    sweep = ("print('sweeping') for i = 1, 1e9 do local p = " + SOLVE
             + " end\n")
    rc, out, err = interrupt([], stdin="ava = require 'avashear'\n" + sweep
                             + "print('after')\n", wait_for="sweeping",
                             delay=1.0)
    check(rc == 0 and out == "sweeping\nafter\n", "the REPL goes on", out, err)
    check("interrupted" in err, "message", err)


def t_interrupt_engine():
    """Ctrl-C inside one long engine call (a calibration of a few seconds:
    3e6 points, as the engine got faster) stops it at once: the engine
    polls the flag the host hands to the binding."""
    calibrate = SOLVE.replace("ava.solve{", "ava.calibrate_angle{ "
                              "mean_velocity = 5.4, points = 3000000, ")
    rc, out, err = interrupt([], stdin="print('calibrating') local a = "
                             + calibrate + "\nprint('after')\n",
                             wait_for="calibrating", delay=1.0)
    check(rc == 0 and out == "calibrating\nafter\n", "the REPL goes on",
          out, err)
    check("interrupted" in err, "message", err)
    check(interrupt.seconds < 3, "stopped %.1f s after Ctrl-C, not at once"
          % interrupt.seconds, err)


# ------------------------------------------------------------------------
# Nothing lost (issue 6): Ctrl-C never leaves a truncated result or
# destroys the previous one
# ------------------------------------------------------------------------

REWRITE = r"""
local ava = require "avashear"
local path, how = arg[1], arg[2]
local a, b = {}, {}
for i = 1, 20000 do a[i] = { "a", i, i * 0.5 } b[i] = { "b", i, i * 0.25 } end
local p = { a = %s, b = %s }
local function write(which)
  if how == "profile" then return assert(p[which]:write_csv(path)) end
  return assert(ava.csv.write(path, which == "a" and a or b))
end
write("a")
print("first")
local n = 0
while true do n = n + 1 write(n %% 2 == 0 and "a" or "b") end
""" % (SOLVE.replace("ava.solve{", "ava.solve{ points = 20000, "),
       SOLVE.replace("ava.solve{", "ava.solve{ points = 20001, "))


def t_interrupt_keeps_files():
    """A script that rewrites one file again and again (ava.csv.write, and
    p:write_csv), stopped by Ctrl-C at various moments: the file is always
    one complete version, never a truncated one.  (A Ctrl-C between the
    temporary file's open and its rename leaves that file behind: hidden,
    for ava.csv.)"""
    path = script("rewrite.lua", REWRITE)
    for how, rows, tag in (("csv", 20000, ("a", "b")),
                           ("profile", None, None)):
        target = os.path.join(TMP, how + ".csv")
        for delay in (0.05, 0.2, 0.4, 0.7):
            rc, out, err = interrupt([path, target, how], wait_for="first",
                                     delay=delay)
            check(rc == 130 and err.startswith("avashear: interrupted!\n"),
                  "%s, %.2f s: exit code %d" % (how, delay, rc), err)
            with open(target) as f:
                lines = f.read().splitlines()
            if how == "csv":
                kinds = {line.split(",")[0] for line in lines}
                check(len(lines) == rows and len(kinds) == 1
                      and kinds <= set(tag), "%s, %.2f s: a complete version"
                      % (how, delay), len(lines), kinds)
            else:  # a header and 20000 or 20001 rows, all with every field
                width = len(lines[0].split(","))
                check(len(lines) in (20001, 20002) and all(
                    len(line.split(",")) == width for line in lines),
                    "%s, %.2f s: a complete version" % (how, delay),
                    len(lines))
        if how == "csv":
            left = [n for n in os.listdir(TMP) if ".tmp" in n]
            check(all(n.startswith(".") for n in left),
                  "csv: a temporary file left behind is hidden", left)


# ------------------------------------------------------------------------
# The REPL on a terminal (a pseudo-terminal): readline, Tab, Ctrl-C
# ------------------------------------------------------------------------

ANSI = re.compile(rb"\x1b\[[0-9;?]*[A-Za-z]|\x1b[=>]|\r")


class Terminal:
    def __init__(self, *args):
        self.pid, self.fd = pty.fork()
        if self.pid == 0:
            e = env(TERM="dumb", INPUTRC="/dev/null")
            os.chdir(TMP)
            os.execve(EXE, [EXE, *args], e)
        self.out = b""

    def send(self, text):
        os.write(self.fd, text.encode())

    def expect(self, pattern, timeout=20):
        """Waits until the output (escapes removed) matches; returns it."""
        deadline = time.time() + timeout
        while True:
            plain = ANSI.sub(b"", self.out).decode(errors="replace")
            if re.search(pattern, plain):
                return plain
            check(time.time() < deadline, "terminal: no " + repr(pattern),
                  plain)
            ready, _, _ = select.select([self.fd], [], [], 0.2)
            if ready:
                try:
                    chunk = os.read(self.fd, 4096)
                except OSError:  # EIO: the program closed the terminal
                    chunk = b""
                check(chunk, "terminal closed before " + repr(pattern), plain)
                self.out += chunk

    def close(self):
        try:
            _, status = os.waitpid(self.pid, 0)
        finally:
            os.close(self.fd)
        return os.waitstatus_to_exitcode(status)


def t_terminal():
    t = Terminal()
    try:
        t.expect(r"avashear \d+\.\d+\.\d+ with Lua 5\.4.*\n.*help\(\).*\n> $")
        # Tab completes a field of the module
        t.send("f = ava.so\t")
        t.expect(r"f = ava\.solve$")
        t.send("\nprint(f == ava.solve)\n")
        t.expect(r"\ntrue\n> $")
        # and help names inside the string after help
        t.send('help "rke.expo\t')
        t.expect(r'help "rke\.exponential"$')  # readline closes the string
        t.send('\n')
        t.expect(r"\nava\.rke\.exponential: .*\n(.|\n)*> $")
        # Ctrl-C during a loop: back to the prompt
        t.send("while true do end\n")
        time.sleep(0.5)
        t.send("\x03")
        t.expect(r"\ninterrupted!\nstack traceback:(.|\n)*> $")
        t.send("print(6 * 7)\n")
        t.expect(r"\n42\n> $")
        # Ctrl-C at the prompt drops the line being typed
        t.send("print(1000 + 1)")
        t.expect(r"print\(1000 \+ 1\)$")
        t.send("\x03")
        t.expect(r"\n> $")
        t.send("print(1000 + 2)\n")
        plain = t.expect(r"\n1002\n> $")
        check("1001" not in plain, "the dropped line did not run", plain)
        # multi-line with the second prompt, and _PROMPT
        t.send("_PROMPT = 'ava> '\nfor i = 1, 2 do\n")
        t.expect(r"\n>> $")
        t.send("print(i) end\n")
        t.expect(r"\n1\n2\nava> $")
        t.send("\x04")  # Ctrl-D: end of input
        rc = t.close()
    except BaseException:
        os.kill(t.pid, signal.SIGKILL)
        raise
    check(rc == 0, "exit code %d" % rc)
    with open(os.path.join(TMP, ".avashear_history")) as f:
        history = f.read()
    check("print(6 * 7)" in history and "1000 + 1" not in history,
          "history in ~/.avashear_history", history)


# ------------------------------------------------------------------------

CASES = {name[2:]: f for name, f in sorted(globals().items())
         if name.startswith("t_") and callable(f)}


def main(argv):
    global EXE, TMP
    if argv[1:] == ["--list"]:
        print(";".join(CASES))
        return 0
    if len(argv) != 3 or (argv[2] != "--all" and argv[2] not in CASES):
        print(__doc__, file=sys.stderr)
        return 2
    EXE = os.path.abspath(argv[1])
    failed = 0
    for name in CASES if argv[2] == "--all" else [argv[2]]:
        TMP = tempfile.mkdtemp(prefix="avashear-cli-")
        try:
            CASES[name]()
            print("ok   " + name)
        except (Failure, AssertionError, subprocess.TimeoutExpired) as e:
            print("FAIL " + name + ": " + str(e))
            failed += 1
        finally:
            shutil.rmtree(TMP, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
