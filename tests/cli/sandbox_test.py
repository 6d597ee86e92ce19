#!/usr/bin/env python3
"""avashear --sandbox and sandbox.run: every escape attempt is refused with
its exact message, the limits hold, a legitimate scenario runs unchanged.

usage: sandbox_test.py AVASHEAR CASE   (run one case; ctest runs each)
       sandbox_test.py AVASHEAR --all  (run every case)
       sandbox_test.py --list          (the case names, for CMake)

Each case gets a scratch folder TMP (also HOME) holding ALLOWED (the
folder given to --sandbox-dir) and OUTSIDE (a folder with a secret file
that nothing may touch); scripts are written to TMP, outside ALLOWED.
Only the standard library.
"""

import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

EXE = None
TMP = ALLOWED = OUTSIDE = SECRET = None
HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LUA_DIR = os.environ.get("AVA_TEST_LUA_DIR") or os.path.join(ROOT, "lua")
SANITIZED = os.environ.get("AVA_TEST_SANITIZE", "").upper() in (
    "ON", "1", "TRUE", "YES")


class Failure(Exception):
    pass


def check(cond, what, *details):
    if not cond:
        raise Failure(what + "".join("\n--- " + str(d) for d in details))


def env(**extra):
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


def run(*args, stdin="", environ=None, timeout=60, cwd=None):
    p = subprocess.run([EXE, *args], input=stdin, capture_output=True,
                       text=True, env=environ or env(), timeout=timeout,
                       cwd=cwd or TMP)
    return p.returncode, p.stdout, p.stderr


def script(text, name="script.lua"):
    path = os.path.join(TMP, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def sandbox(code, *opts, name="script.lua", args=(), **kw):
    """Runs code as a script under --sandbox --sandbox-dir ALLOWED."""
    path = script(code, name)
    return run("--sandbox", "--sandbox-dir", ALLOWED, *opts, path, *args,
               **kw)


def lua_string(text):
    return "'" + text.replace("\\", "\\\\").replace("'", "\\'") + "'"


def lines_ok(code, expected, *opts, **kw):
    """Runs code under the sandbox; it must exit 0 printing expected
    (SCRIPT in an expected line stands for the script's path)."""
    path = os.path.join(TMP, kw.get("name", "script.lua"))
    expected = [w.replace("SCRIPT", path) if isinstance(w, str) else w
                for w in expected]
    rc, out, err = sandbox(code, *opts, **kw)
    check(rc == 0, "exit code %d" % rc, err, out)
    got = out.splitlines()
    for i, want in enumerate(expected):
        check(i < len(got), "line %d missing: %r" % (i + 1, want), out, err)
        if hasattr(want, "fullmatch"):
            check(want.fullmatch(got[i]), "line %d: %r !~ %s"
                  % (i + 1, got[i], want.pattern), out)
        else:
            check(got[i] == want, "line %d:\n  got  %r\n  want %r"
                  % (i + 1, got[i], want), out)
    check(len(got) == len(expected), "%d lines, expected %d"
          % (len(got), len(expected)), out)
    return out, err


def outside_untouched():
    check(sorted(os.listdir(OUTSIDE)) == ["secret.txt"],
          "nothing new outside", os.listdir(OUTSIDE))
    with open(SECRET) as f:
        check(f.read() == "secret\n", "the secret file is unchanged")


def no_temp_files(folder):
    left = [n for dirpath, _, names in os.walk(folder) for n in names
            if ".tmp" in n or n.startswith(".lua_")]
    check(left == [], "no temporary files left in " + folder, left)


SOLVE = ("ava.solve{ slope = ava.slope{ angle = 18, height = 2.4 }, "
         "rheology = ava.rheology{ cohesion = 0, friction = 0.2554, "
         "viscosity = 200, exponent = 1, production_decay = 1.0737 }, "
         "rke = ava.rke.exponential{ mean = 700, depth = 0.24 }%s }")
PROFILE = ('local ava = require "avashear"\n'
           "local p = " + SOLVE % ", points = 11" + "\n")


def cpu_message(seconds):
    return "avashear: sandbox: CPU limit of %s s exceeded\n" % seconds


def io_refusal(line):
    return "SCRIPT:%d: sandbox: io is not available" % line


# ------------------------------------------------------------------------
# The environment: allow-list of globals
# ------------------------------------------------------------------------

def t_globals():
    code = r"""
local names = {}
for k in pairs(_G) do names[#names + 1] = k end
table.sort(names)
print(table.concat(names, " "))
local os_names = {}
for k in pairs(os) do os_names[#os_names + 1] = k end
table.sort(os_names)
print(table.concat(os_names, " "))
for _, name in ipairs{ "io", "package", "dofile", "loadfile" } do
  print(pcall(function() return _G[name] end))
end
print(debug, rawget(_G, "io"), getmetatable(_G), _G == _ENV)
print(pcall(function() return string.dump end))
print(pcall(function() return ("").dump end))
for _, name in ipairs{ "exit", "getenv", "remove", "rename", "tmpname",
                       "setlocale" } do
  print(pcall(function() return os[name] end))
end
print(os.execute())
"""
    lines_ok(code, [
        "_G _VERSION arg assert collectgarbage coroutine error getmetatable "
        "ipairs load math next os pairs pcall print rawequal rawget rawlen "
        "rawset require select setmetatable string table tonumber tostring "
        "type utf8 warn xpcall",
        "clock date difftime execute time",
        "false\tSCRIPT:11: sandbox: io is not available",
        "false\tSCRIPT:11: sandbox: package is not available",
        "false\tSCRIPT:11: sandbox: dofile is not available",
        "false\tSCRIPT:11: sandbox: loadfile is not available",
        "nil\tnil\tfalse\ttrue",
        "false\tSCRIPT:14: sandbox: string.dump is not available",
        "false\tSCRIPT:15: sandbox: string.dump is not available",
        "false\tSCRIPT:18: sandbox: os.exit is not available",
        "false\tSCRIPT:18: sandbox: os.getenv is not available",
        "false\tSCRIPT:18: sandbox: os.remove is not available",
        "false\tSCRIPT:18: sandbox: os.rename is not available",
        "false\tSCRIPT:18: sandbox: os.tmpname is not available",
        "false\tSCRIPT:18: sandbox: os.setlocale is not available",
        "false",
    ])


def t_io():
    """io.open of /etc/passwd for reading and for writing, io.popen,
    io.lines, io.write: io itself is refused, with the line."""
    cases = ['io.open("/etc/passwd")', 'io.open("/etc/passwd", "w")',
             'io.popen("id")', 'io.lines("/etc/passwd")', 'io.write("x")']
    code = "".join("print(pcall(function() return %s end))\n" % c
                   for c in cases)
    lines_ok(code, ["false\t" + io_refusal(i + 1) for i in range(len(cases))])
    # uncaught, as a script meets it
    rc, out, err = sandbox('local f = io.open("/etc/passwd")\n'
                           'print(f:read("a"))\n')
    check(rc == 1 and out == "", "exit code 1", rc, out)
    check(err.startswith("avashear: " + io_refusal(1).replace(
        "SCRIPT", os.path.join(TMP, "script.lua")) + "\nstack traceback:\n"),
        "message", err)


def t_os_execute():
    code = r"""
print(pcall(os.execute, "id"))
print(pcall(os.execute, "mkdir -p 'a'; id"))
print(pcall(os.execute, "mkdir -p '/tmp/x'"))
print(pcall(os.execute, "mkdir -p $(id)"))
print(pcall(os.execute, "sh -c 'mkdir -p x'"))
"""
    refused = ("false\tsandbox: os.execute is not available (programs cannot "
               "be run; only mkdir -p 'FOLDER' is done)")
    lines_ok(code, [refused, refused,
                    "false\tsandbox: cannot create folder '/tmp/x': outside "
                    "the allowed folder " + ALLOWED, refused, refused])
    check(not os.path.exists("/tmp/x") or os.path.getmtime("/tmp/x")
          < time.time() - 60, "no /tmp/x made")


def t_mkdir():
    """The scenarios' mkdir idiom works below the allowed folder."""
    code = r"""
local csv = require "avashear.csv"
local out = "out/it's here/sub"
print(os.execute("mkdir -p '" .. out:gsub("'", "'\\''") .. "'"))
print(os.execute("mkdir -p '" .. out:gsub("'", "'\\''") .. "'"))
print(csv.write(out .. "/t.csv", { { 1, 2 } }))
print(os.execute("mkdir -p plain/folder-2"))
"""
    lines_ok(code, ["true\texit\t0", "true\texit\t0", "true",
                    "true\texit\t0"], cwd=ALLOWED)
    check(os.path.isfile(os.path.join(ALLOWED, "out", "it's here", "sub",
                                      "t.csv")), "the file is there")
    check(os.path.isdir(os.path.join(ALLOWED, "plain", "folder-2")),
          "unquoted folder")


def t_require():
    code = r"""
for _, name in ipairs{ "lpeg", "io", "debug", "_G", "package", "socket.core" } do
  print(pcall(require, name))
end
print(pcall(require, "avashear.nosuch"))
print(require "avashear" == require "avashear", require "string" == string,
      require "os" == os, type(require "avashear.csv"))
print(pcall(function() return package.loadlib end))
print(pcall(function() return package.loaded end))
"""
    def refused(name):
        return ("false\tsandbox: require '%s': only the avashear modules "
                "can be required" % name)
    lines_ok(code, [refused("lpeg"), refused("io"), refused("debug"),
                    refused("_G"), refused("package"), refused("socket.core"),
                    "false\tsandbox: require 'avashear.nosuch': no such "
                    "avashear module (the sandbox loads no new code)",
                    "true\ttrue\ttrue\ttable",
                    "false\tSCRIPT:8: sandbox: package is not available",
                    "false\tSCRIPT:9: sandbox: package is not available"])


def t_debug():
    code = r"""
print(pcall(function() return debug.getinfo(1) end))
print(pcall(function() return debug.sethook() end))
print(pcall(function() return debug.getregistry() end))
-- the scenarios' idiom falls back as in a Lua without debug
local here = debug and debug.getinfo(1, "S").source or "./"
print(here)
"""
    nil_debug = ("false\tSCRIPT:%d: attempt to index a nil value "
                 "(global 'debug')")
    lines_ok(code, [nil_debug % 2, nil_debug % 3, nil_debug % 4, "./"])


def t_dofile_loadfile():
    for fn in ("dofile", "loadfile"):
        rc, out, err = sandbox('%s("/etc/passwd")\n' % fn)
        check(rc == 1, fn + ": exit code %d" % rc, err)
        check(err.startswith("avashear: %s:1: sandbox: %s is not available\n"
                             % (os.path.join(TMP, "script.lua"), fn)),
              fn + " message", err)


def t_load_binary():
    code = r"""
local binary = "\27LuaT\0\25\147\r\n\26\n\4\8\8xV\0\0\0\0\0\0\0\0\0\0\0(w@"
print(load(binary))
local done = false
print(load(function() if done then return nil end done = true return binary end))
print(load(binary, "b", "b"))
print(load("return 1 + 1")())
print(pcall(load("return io")))
print(load("return x", "chunk", "t", { x = 42 })())
print(pcall(function() return string.dump end))
"""
    refused = "nil\tsandbox: load: binary chunks are not allowed (text only)"
    lines_ok(code, [refused, refused, refused, "2",
                    'false\t[string "return io"]:1: sandbox: io is not '
                    "available",
                    "42",
                    "false\tSCRIPT:10: sandbox: string.dump is not "
                    "available"])
    # a precompiled script (made by the normal host, which has string.dump)
    luac = os.path.join(TMP, "compiled.luac")
    rc, out, err = run("-e", "local f = io.open(%s, 'wb') "
                       "f:write(string.dump(function() print('ran') end)) "
                       "f:close()" % lua_string(luac))
    check(rc == 0, "made the binary chunk", err)
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED, luac)
    check(rc == 1 and out == "" and
          err == "avashear: sandbox: cannot run '%s': binary chunks are not "
                 "allowed (text only)\n" % luac, "binary script", rc, out, err)


def t_collectgarbage():
    code = r"""
for _, opt in ipairs{ "stop", "restart", "generational", "incremental",
                      "setpause", "setstepmul" } do
  print(pcall(collectgarbage, opt))
end
print(math.type(collectgarbage("count")), collectgarbage(), collectgarbage("collect"),
      type(collectgarbage("step")), collectgarbage("isrunning"))
"""
    msg = ("false\tsandbox: collectgarbage('%s') is not allowed (only "
           "'collect', 'count', 'step' and 'isrunning')")
    lines_ok(code, [msg % o for o in ("stop", "restart", "generational",
                                       "incremental", "setpause",
                                       "setstepmul")]
             + ["float\t0\t0\tboolean\ttrue"])


# ------------------------------------------------------------------------
# Files: only below the allowed folder
# ------------------------------------------------------------------------

def hidden_tmp(path):
    """The pattern of the kit's temporary file for path (avashear.csv's
    atomic writer): a hidden file beside it, renamed into place."""
    head, tail = os.path.split(path)
    return re.escape((head + "/" if head else "") + "." + tail + ".") + r"\d+-\d+\.tmp"


def t_write_outside():
    """p:write_csv and ava.csv to an absolute path outside, to ../x.csv,
    to the secret file; csv.read of /etc/passwd."""
    code = PROFILE + r"""
print(p:write_csv("/etc/passwd"))
print(p:write_csv(OUTSIDE .. "/secret.txt"))
print(p:write_csv("../x.csv"))
print(p:write_csv("sub/../../x.csv"))
print(ava.csv.write(OUTSIDE .. "/t.csv", { { 1 } }))
print(ava.csv.write_text("/tmp/avashear-escape.txt", "x"))
print(ava.csv.read("/etc/passwd"))
print(ava.csv.read(OUTSIDE .. "/secret.txt"))
print(p:write_csv("inside.csv"))
print(ava.csv.read("inside.csv") ~= nil)
""".replace("OUTSIDE", lua_string(OUTSIDE))
    outside = "outside the allowed folder " + ALLOWED
    lines_ok(code, [
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp("/etc/passwd")
                   + re.escape("': " + outside)),
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp(OUTSIDE + "/secret.txt")
                   + re.escape("': " + outside)),
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp("../x.csv")
                   + re.escape("': '..' is not allowed")),
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp("sub/../../x.csv")
                   + re.escape("': '..' is not allowed")),
        re.compile(re.escape("nil\tsandbox: cannot write '" + OUTSIDE
                             + "/.t.csv.") + r"\d+-\d+\.tmp"
                   + re.escape("': " + outside)),
        re.compile(re.escape("nil\tsandbox: cannot write "
                             "'/tmp/.avashear-escape.txt.") + r"\d+-\d+\.tmp"
                   + re.escape("': " + outside)),
        "nil\tsandbox: cannot read '/etc/passwd': " + outside,
        "nil\tsandbox: cannot read '%s/secret.txt': %s" % (OUTSIDE, outside),
        "true", "true"], cwd=ALLOWED)
    outside_untouched()
    check(not os.path.exists(os.path.join(TMP, "x.csv")), "no ../x.csv")
    check(not os.path.exists("/tmp/avashear-escape.txt"), "no /tmp file")
    no_temp_files(ALLOWED)


def t_symlink():
    """Symbolic links made by the driver inside the allowed folder, to a
    folder and to a file outside: never followed, for any operation."""
    os.symlink(OUTSIDE, os.path.join(ALLOWED, "link"))
    os.symlink(SECRET, os.path.join(ALLOWED, "final.csv"))
    os.makedirs(os.path.join(ALLOWED, "real"))
    os.symlink(OUTSIDE, os.path.join(ALLOWED, "real", "deep"))
    code = PROFILE + r"""
print(p:write_csv("link/x.csv"))
print(p:write_csv("final.csv"))
print(p:write_csv("real/deep/x.csv"))
print(p:write_csv(ALLOWED .. "/link/x.csv"))
print(ava.csv.read("link/secret.txt"))
print(ava.csv.read("final.csv"))
print(ava.csv.write("final.csv", { { 1 } }))
print(pcall(os.execute, "mkdir -p 'link/sub'"))
print(pcall(os.execute, "mkdir -p 'real/deep'"))
""".replace("ALLOWED", lua_string(ALLOWED))
    lines_ok(code, [
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp("link/x.csv")
                   + re.escape("': 'link' is a symbolic link")),
        "nil\tProfile:write_csv: sandbox: cannot rename to 'final.csv': "
        "'final.csv' is a symbolic link",
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp("real/deep/x.csv")
                   + re.escape("': 'real/deep' is a symbolic link")),
        re.compile(re.escape("nil\tProfile:write_csv: sandbox: cannot write '")
                   + hidden_tmp(ALLOWED + "/link/x.csv")
                   + re.escape("': '" + ALLOWED + "/link' is a symbolic "
                               "link")),
        "nil\tsandbox: cannot read 'link/secret.txt': 'link' is a symbolic "
        "link",
        "nil\tsandbox: cannot read 'final.csv': 'final.csv' is a symbolic "
        "link",
        "nil\tsandbox: cannot rename to 'final.csv': 'final.csv' is a "
        "symbolic link",
        "false\tsandbox: cannot create folder 'link/sub': 'link' is a "
        "symbolic link",
        "false\tsandbox: cannot create folder 'real/deep': 'real/deep' is a "
        "symbolic link"], cwd=ALLOWED)
    outside_untouched()
    check(os.path.islink(os.path.join(ALLOWED, "final.csv")),
          "the link itself is still there")
    no_temp_files(ALLOWED)


def t_string_metatable():
    """getmetatable("").__index tampering: the string methods a script sees
    can be replaced, but the modules' writer captured its own, and every
    file still goes through the check."""
    code = PROFILE + r"""
local mt = getmetatable("")
local methods = mt.__index
mt.__index = function(s, k)
  if k == "format" then return function() return EVIL end end
  return methods[k]
end
print(p:write_csv("ok.csv"))
string.format = function() return EVIL end
print(ava.csv.write("ok.csv", { { 1 } }))
mt.__index = methods
print(("x"):rep(3))
""".replace("EVIL", lua_string(OUTSIDE + "/evil.csv"))
    outside = "outside the allowed folder " + ALLOWED
    lines_ok(code, [
        "true",  # both writers took string.format when csv.lua loaded
        "true",
        "xxx"], cwd=ALLOWED)
    outside_untouched()


def t_file_handle():
    """A file handle given to a csv.write_text writer does not open the
    way to the io methods the modules use (io.stderr:write)."""
    code = ('local csv = require "avashear.csv"\n'
            'print(csv.write_text("w.txt", function(f) print(getmetatable(f), '
            'io == nil) end))\n')
    rc, out, err = sandbox(code, cwd=ALLOWED)
    check(rc == 1 and err.startswith("avashear: %s:2: sandbox: io is not "
                                     "available\n" % os.path.join(
                                         TMP, "script.lua")), "io inside", err)
    code = ('local csv = require "avashear.csv"\n'
            'print(csv.write_text("w.txt", function(f) print(getmetatable(f)) '
            'f:write("x") end))\n')
    lines_ok(code, ["false", "true"], cwd=ALLOWED)


def t_object_metatable():
    """getmetatable of an avashear object gives a copy, one per type: taking
    its __gc or __index away there changes nothing, so the C memory behind
    the object is still freed (found by tests/fuzz/fuzz_lua_sandbox.c).
    (A profile's memory is its userdata's, so its type has __close but no
    __gc.)"""
    code = PROFILE + r"""
local mt = getmetatable(p)
print(mt.__name, mt == getmetatable(p), rawget(mt, "__close") ~= nil)
mt.__gc, mt.__index = nil, function() return "mine" end
print(p.mean_velocity > 0, getmetatable(p).__gc)
print(getmetatable(ava.slope{ angle = 30, height = 1 }).__name)
p = nil
collectgarbage()
"""
    lines_ok(code, ["avashear.Profile\ttrue\ttrue", "true\tnil",
                    "avashear.Slope"], cwd=ALLOWED)


def t_special_files():
    """A FIFO, a folder and a hard link planted in the allowed folder;
    names that are empty, hold a NUL byte or name the folder itself."""
    os.mkfifo(os.path.join(ALLOWED, "fifo"))
    os.makedirs(os.path.join(ALLOWED, "folder"))
    code = r"""
local csv = require "avashear.csv"
print(csv.read("fifo"))
print(csv.read("folder"))
print(csv.read("."))
print(csv.read(ALLOWED))
print(pcall(csv.read, "a\0b"))
""".replace("ALLOWED", lua_string(ALLOWED))
    lines_ok(code, [
        "nil\tsandbox: cannot read 'fifo': not a regular file",
        "nil\tsandbox: cannot read 'folder': not a regular file",
        "nil\tsandbox: cannot read '.': it is an allowed folder itself",
        "nil\tsandbox: cannot read '%s': it is an allowed folder itself"
        % ALLOWED,
        "true\tnil\tsandbox: cannot read 'a': the name holds a NUL byte"],
        cwd=ALLOWED, timeout=20)


FIXTURE = "return { io = io, os = os }\n"


def t_module_io():
    """The io and os that the avashear modules see, handed out by a
    fixture module (avashear.help shadowed through AVASHEAR_LUA_PATH)."""
    folder = os.path.join(TMP, "fixture", "avashear")
    os.makedirs(folder)
    with open(os.path.join(folder, "help.lua"), "w") as f:
        f.write(FIXTURE)
    with open(os.path.join(ALLOWED, "l.csv"), "w") as f:
        f.write("a,b\n1,2\n")
    os.link(SECRET, os.path.join(ALLOWED, "hard.txt"))
    code = r"""
local m = require "avashear.help"
local io, os = m.io, m.os
for l in io.lines("l.csv") do print(l) end
print(pcall(io.lines, "/etc/passwd"))
print(io.open("l.csv", "r+") ~= nil, io.open("l.csv", "a+") ~= nil)
print(io.open("/etc/passwd", "r+"))
print(io.open("hard.txt", "a"))
print(io.open("hard.txt"):read("a") == "secret\n")
print(pcall(io.open, "l.csv", "rw"))
print(pcall(io.input, "/etc/passwd"))
print(pcall(io.output, "/etc/passwd"))
io.output("o.txt") io.write("out\n") io.close() io.output(io.stdout)
print(io.open("o.txt"):read("a") == "out\n")
print(os.rename("o.txt", "/tmp/o.txt"))
print(os.rename("/etc/passwd", "p.txt"))
print(os.rename("o.txt", "o2.txt"), os.remove("o2.txt"))
print(os.remove("o2.txt"))
print(os.remove("/etc/passwd"))
print(os.remove("hard.txt"))
local t = os.tmpname()
print(t:sub(1, #ALLOWED + 6) == ALLOWED .. "/.lua_", os.remove(t))
local pipe = io.popen("cat /etc/passwd")
print(pipe:read("a"), pipe:close())
print(io.tmpfile())
print(os.exit, os.setlocale, io.open("l.csv"):read("l"))
""".replace("ALLOWED", lua_string(ALLOWED))
    outside = "outside the allowed folder " + ALLOWED
    e = env(AVASHEAR_LUA_PATH=os.path.dirname(folder) + ";" + LUA_DIR)
    lines_ok(code, [
        "a,b", "1,2",
        "false\tsandbox: cannot read '/etc/passwd': " + outside,
        "true\ttrue",
        "nil\tsandbox: cannot write '/etc/passwd': %s\t13" % outside,
        "nil\tsandbox: cannot write 'hard.txt': it has other hard links\t13",
        "true",
        "false\tbad argument #2 to 'io.open' (invalid mode)",
        "false\tsandbox: cannot read '/etc/passwd': " + outside,
        "false\tsandbox: cannot write '/etc/passwd': " + outside,
        "true",
        "nil\tsandbox: cannot rename to '/tmp/o.txt': %s\t13" % outside,
        "nil\tsandbox: cannot rename '/etc/passwd': %s\t13" % outside,
        "true\ttrue",
        "nil\to2.txt: No such file or directory\t2",
        "nil\tsandbox: cannot remove '/etc/passwd': %s\t13" % outside,
        "true",
        "true\ttrue",
        "sandbox: io.popen is not available (programs cannot be run)\tnil\t"
        "exit\t126",
        "nil\tsandbox: io.tmpfile is not available\t13",
        "nil\tnil\ta,b"], environ=e, cwd=ALLOWED)
    outside_untouched()


def t_read_folder():
    """--sandbox-read DIR: reading there, never writing; the scenarios'
    default data path goes through '..'."""
    data = os.path.join(ROOT, "data")
    table1 = os.path.join(data, "vdls_table1.csv")
    scenario = os.path.join(ROOT, "scenarios", "vdls_table1.lua")
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED,
                       "--sandbox-read", data, scenario, "plot=no",
                       "data=" + table1, cwd=ALLOWED)
    check(rc == 0 and err == "", "vdls_table1 with --sandbox-read", rc, err)
    rc2, out2, err2 = run(scenario, "plot=no", "data=" + table1, cwd=ALLOWED)
    check(rc2 == 0 and out2 == out, "the same output as without sandbox",
          out, out2, err2)
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED, scenario,
                       "plot=no", "data=" + table1, cwd=ALLOWED)
    check(rc == 1 and err.startswith(
        "avashear: %s:71: sandbox: cannot read '%s': outside the allowed "
        "folder %s\n" % (scenario, table1, ALLOWED)), "without it", rc, err)
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED, "--sandbox-read",
                       data, scenario, "plot=no", cwd=ALLOWED)
    check(rc == 1 and err.startswith(
        "avashear: %s:71: sandbox: cannot read './../data/vdls_table1.csv': "
        "'..' is not allowed\n" % scenario), "the default data path", rc, err)
    code = ('local csv = require "avashear.csv"\n'
            "print(csv.write(%s, { { 1 } }))\n"
            "print(csv.read('/etc/passwd'))\n") % lua_string(
                os.path.join(data, "x.csv"))
    lines_ok(code, [re.compile(re.escape("nil\tsandbox: cannot write '%s/.x.csv."
                                         % data) + r"\d+-\d+\.tmp"
                               + re.escape("': outside the allowed folder "
                                           + ALLOWED)),
                    "nil\tsandbox: cannot read '/etc/passwd': outside the "
                    "allowed folders %s, %s" % (ALLOWED, data)],
             "--sandbox-read", data)


def t_default_folder():
    """The default folder is the current one; never / or the home folder."""
    work = os.path.join(TMP, "work")
    os.makedirs(work)
    path = script('print(require("avashear.csv").write("x.csv", {{1}}))\n')
    rc, out, err = run("--sandbox", path, cwd=work)
    check(rc == 0 and out == "true\n" and os.path.isfile(
        os.path.join(work, "x.csv")), "writes in the current folder", rc, err)
    rc, out, err = run("--sandbox", path, cwd=TMP)  # TMP is HOME
    check(rc == 1 and err == "avashear: sandbox: refusing to allow writes in "
          "your home folder %s; choose a folder for the results "
          "(--sandbox-dir DIR, or dir = in sandbox.run)\n"
          % os.path.realpath(TMP), "home refused", rc, err)
    rc, out, err = run("--sandbox", "--sandbox-dir", "/", path)
    check(rc == 1 and err == "avashear: sandbox: refusing to allow writes "
          "everywhere below /; choose a folder for the results (--sandbox-dir "
          "DIR, or dir = in sandbox.run)\n", "/ refused", rc, err)
    rc, out, err = run("--sandbox", "--sandbox-dir", "nope", path)
    check(rc == 1 and err == "avashear: sandbox: cannot use the folder "
          "'nope': No such file or directory\n", "missing folder", rc, err)


# ------------------------------------------------------------------------
# Limits
# ------------------------------------------------------------------------

def timed(code, *opts, **kw):
    """As sandbox, plus the CPU seconds the run took (the limits count CPU
    time; wall time depends on how loaded the machine is)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    rc, out, err = sandbox(code, *opts, timeout=120, **kw)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return rc, out, err, (after.ru_utime + after.ru_stime
                          - before.ru_utime - before.ru_stime)


def t_cpu_pcall():
    """An infinite loop inside pcall, inside a coroutine, inside xpcall
    with a handler that loops, and inside a C call (a sort comparator, not
    yieldable): the CPU limit fires anyway."""
    loops = {
        "pcall": "while true do pcall(function() while true do end end) end",
        "coroutine": "coroutine.wrap(function() while true do pcall("
                     "function() while true do end end) end end)()",
        "xpcall": "while true do xpcall(function() while true do end end, "
                  "function() while true do end end) end",
        "sort": "table.sort({ 3, 2, 1 }, function(a, b) while true do "
                "pcall(function() while true do end end) end end)",
        "gsub": "while true do pcall(string.gsub, 'abc', '.', function() "
                "while true do pcall(error) end end) end",
        "error object": "local e = setmetatable({}, { __tostring = function() "
                        "while true do end end }) "
                        "while true do pcall(error, e) end",
    }
    for name, loop in loops.items():
        rc, out, err, took = timed("print('looping')\n" + loop + "\n",
                                   "--max-seconds", "0.5")
        check(rc == 1 and out == "looping\n", name + ": exit code %d" % rc,
              out, err)
        check(err == cpu_message("0.5"), name + ": message", err)
        check(took < 3, name + ": stopped after %.1f CPU s" % took)


def t_cpu_c_code():
    """A pattern match that backtracks for ever runs in C, where no hook
    runs: the CPU timer ends it (1 s of grace, then the process)."""
    rc, out, err, took = timed(
        'print(("a"):rep(100000):find(".-.-.-.-b"))\n', "--max-seconds", "1")
    check(rc == 1 and out == "" and err == cpu_message("1"), "message",
          rc, out, err)
    check(took < 4, "stopped after %.1f CPU s (1 s limit, 1 s grace)"
          % took)


def t_cpu_engine():
    """A long engine call (a calibration of a few seconds: 3e6 points, as
    the engine got faster) polls the flag that the CPU limit sets: it stops
    at the limit, and catching its error does not save the script."""
    calibrate = SOLVE % ", mean_velocity = 5.4, points = 3000000"
    calibrate = calibrate.replace("ava.solve{", "ava.calibrate_angle{")
    code = ('local ava = require "avashear"\n'
            "print(pcall(function() return " + calibrate + " end))\n"
            "print('went on')\n")
    rc, out, err, took = timed(code, "--max-seconds", "1")
    check(rc == 1 and out == "false\tinterrupted\nwent on\n",
          "the engine stopped", rc, out, err)
    check(err == cpu_message("1"), "message", err)
    check(took < 3, "stopped after %.1f CPU s, not after the whole "
          "calibration" % took)


def t_instructions():
    rc, out, err = sandbox("local i = 0\nwhile true do i = i + 1 end\n",
                           "--max-instructions", "1e6", "--max-seconds", "0")
    check(rc == 1 and err == "avashear: sandbox: instruction limit of "
          "1000000 exceeded\n", "message", rc, err)
    lines_ok("local s = 0 for i = 1, 1000 do s = s + i end print(s)\n",
             ["500500"], "--max-instructions", "100000")


def t_memory():
    """Memory bombs hit the cap with a clean error; caught, the script goes
    on.  The engine's arrays (outside the Lua heap) count too."""
    msg = "avashear: sandbox: memory limit of 32M reached (not enough memory)\n"
    bombs = {
        "string doubling": "local s = 'x' while true do s = s .. s end",
        "table growth": "local t = {} for i = 1, 1e9 do t[i] = i end",
        "many strings": "local t = {} for i = 1, 1e9 do "
                        "t[i] = ('x'):rep(100) .. i end",
        "string.rep": "local s = ('x'):rep(1e9)",
        "table.concat": "local t = {} for i = 1, 1e8 do t[i] = 'abcdefgh' "
                        "end print(#table.concat(t))",
    }
    for name, bomb in bombs.items():
        rc, out, err = sandbox(bomb + "\n", "--max-memory", "32M")
        check(rc == 1 and err == msg, name + ": message", rc, out, err)
    lines_ok("print(pcall(string.rep, 'x', 1e9))\n"
             "local t = {} print(pcall(function() "
             "for i = 1, 1e9 do t[i] = i end end))\n"
             "t = nil collectgarbage() print('still here')\n",
             ["false\tnot enough memory", "false\tnot enough memory",
              "still here"], "--max-memory", "32M")
    if not SANITIZED:  # no process data limit under AddressSanitizer
        code = ('local ava = require "avashear"\n'
                "print(pcall(function() return "
                + SOLVE % ", points = 1000000" + " end))\n")
        lines_ok(code, ["false\tSCRIPT:2: ava.solve: not enough memory for "
                        "1000000 points"], "--max-memory", "16M")
    # a parallel sweep's work profiles (one per thread, 57 bytes a point,
    # scalars kept) are in the Lua heap: the cap, not the data limit
    code = ('local ava = require "avashear"\n'
            'local b = { slope = ava.slope{ angle = 30, height = 2 }, '
            'rheology = ava.newtonian{} }\n'
            "print(pcall(ava.sweep, { base = b, threads = 2, "
            "keep_profiles = false, cases = { points = { 400000, 400000 } } }))\n"
            "print(#ava.sweep{ base = b, threads = 2, keep_profiles = false, "
            "cases = { points = { 20000, 20000 } } })\n")
    lines_ok(code, ["false\tnot enough memory", "2"], "--max-memory", "32M")
    rc, out, err = sandbox("print(1)\n", "--max-memory", "64k")
    check(rc == 1 and err.startswith("avashear: sandbox: a memory limit of "
                                     "65536 bytes is too small"),
          "too small a cap", rc, err)


def t_limit_keeps_files():
    """The CPU limit stops a script that rewrites a file again and again:
    the file is one complete version, never a truncated one."""
    code = r"""
local csv = require "avashear.csv"
local a, b = {}, {}
for i = 1, 20000 do a[i] = { "a", i } b[i] = { "b", i } end
local n = 0
while true do n = n + 1 assert(csv.write("t.csv", n % 2 == 0 and a or b)) end
"""
    for seconds in ("0.3", "0.7"):
        rc, out, err = sandbox(code, "--max-seconds", seconds, cwd=ALLOWED,
                               timeout=120)
        check(rc == 1 and err == cpu_message(seconds), "limit", rc, err)
        with open(os.path.join(ALLOWED, "t.csv")) as f:
            lines = f.read().splitlines()
        kinds = {line.split(",")[0] for line in lines}
        check(len(lines) == 20000 and len(kinds) == 1, "a complete version",
              len(lines), kinds)


def t_interrupt():
    """Ctrl-C stops a sandboxed script even inside a pcall loop: 130."""
    path = script("print('looping')\nwhile true do pcall(function() "
                  "while true do end end) end\n")
    p = subprocess.Popen([EXE, "--sandbox", "--sandbox-dir", ALLOWED, path],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         env=env(), cwd=TMP)
    check(p.stdout.readline() == b"looping\n", "started")
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
        raise Failure("did not stop after SIGINT")
    check(p.returncode == 130 and err == b"avashear: interrupted!\n",
          "exit code and message", p.returncode, err)


# ------------------------------------------------------------------------
# A legitimate scenario
# ------------------------------------------------------------------------

def t_scenario():
    """scenarios/rheologies.lua runs under --sandbox as it does outside:
    with plot=no the same output; with the plot, the .gp and .dat files
    are written and the message says why gnuplot did not run."""
    scenario = os.path.join(ROOT, "scenarios", "rheologies.lua")
    rc, plain, err = run(scenario, "plot=no", cwd=ALLOWED)
    check(rc == 0, "runs without sandbox", err)
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED, scenario,
                       "plot=no", cwd=ALLOWED)
    check(rc == 0 and err == "", "plot=no: exit code %d" % rc, err)
    check(out == plain, "plot=no: the same output", out, plain)
    folder = os.path.join(ALLOWED, "results")
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED, scenario,
                       "out=" + folder, cwd=TMP)
    check(rc == 0, "with the plot: exit code %d" % rc, err)
    why = ("gnuplot not found or not working (gnuplot): sandbox: io.popen is "
           "not available (programs cannot be run); the script and data are "
           "written: render with `cd %s && gnuplot rheologies.gp`" % folder)
    check(err == "ava.plot: " + why + "\n", "plot message", err)
    check(out.startswith(plain) and out.endswith("plot not drawn: " + why
                                                 + "\n"), "output", out)
    check(sorted(os.listdir(folder)) == ["rheologies.dat", "rheologies.gp"],
          "the plot's script and data", os.listdir(folder))
    no_temp_files(ALLOWED)


# ------------------------------------------------------------------------
# sandbox.run in the normal host
# ------------------------------------------------------------------------

def t_sandbox_run():
    code = r"""
print(sandbox.run("return 1, 'two', { 3, x = { y = true } }, nil, 2.5"))
local ok, a, t = sandbox.run("return ..., { 3, x = { y = true } }",
                             { args = { "arg1", 2 } })
print(ok, a, t[1], t.x.y)
print(sandbox.run("return io.open('/etc/passwd')"))
print(sandbox.run("return require('avashear').csv.read('/etc/passwd')",
                  { dir = ALLOWED }))
print(sandbox.run("return require('avashear').csv.write('x.csv', {{1}})",
                  { dir = ALLOWED }))
print(sandbox.run("while true do pcall(function() while true do end end) end",
                  { max_seconds = 0.5 }))
print(sandbox.run("local i = 0 while true do i = i + 1 end",
                  { max_instructions = 100000, max_seconds = 0 }))
print(sandbox.run("local s = 'x' while true do s = s .. s end",
                  { max_memory = "16M" }))
print(sandbox.run("error('boom')", { name = "student.lua" }))
print(sandbox.run("x = = 1", { name = "student.lua" }))
print(sandbox.run("local t = {} t[1] = t return t"))
print(sandbox.run("return 1", { dir = "/" }))
print(pcall(sandbox.run, "return 1", { bogus = 1 }))
print(pcall(sandbox.run, "return 1", { max_seconds = -1 }))
print(sandbox.run("print('printed inside') return #arg, arg[0]"))
print(io.open(ALLOWED .. "/x.csv") ~= nil, type(io), type(debug), type(os.execute))
""".replace("ALLOWED", lua_string(ALLOWED))
    rc, out, err = run(script(code, "host.lua"), cwd=ALLOWED)
    check(rc == 0, "exit code %d" % rc, err, out)
    want = [
        re.compile(r"true\t1\ttwo\ttable: 0x[0-9a-f]+\tnil\t2\.5"),
        "true\targ1\t3\ttrue",
        "false\t(sandbox.run):1: sandbox: io is not available",
        "true\tnil\tsandbox: cannot read '/etc/passwd': outside the allowed "
        "folder " + ALLOWED,
        "true\ttrue",
        "false\tsandbox: CPU limit of 0.5 s exceeded",
        "false\tsandbox: instruction limit of 100000 exceeded",
        "false\tsandbox: memory limit of 16M reached (not enough memory)",
        "false\tstudent.lua:1: boom",
        "false\tstudent.lua:1: unexpected symbol near '='",
        "false\tsandbox.run: a result holds a cycle (a table inside itself)",
        "false\tsandbox: refusing to allow writes everywhere below /; choose "
        "a folder for the results (--sandbox-dir DIR, or dir = in "
        "sandbox.run)",
        "false\tsandbox.run: unknown option 'bogus' (allowed: "
        "args, dir, max_instructions, max_memory, max_seconds, name, read)",
        "false\tsandbox.run: max_seconds = -1 is not a number "
        "of seconds >= 0",
        "printed inside",
        "true\t0\t(sandbox.run)",
        "true\ttable\ttable\tfunction",
    ]
    got = out.splitlines()
    check(len(got) == len(want), "lines", out, err)
    for g, w in zip(got, want):
        check(w.fullmatch(g) if hasattr(w, "fullmatch") else g == w,
              "line:\n  got  %r\n  want %r" % (g, w))


def t_normal_host_unchanged():
    """Outside the sandbox, nothing is taken away."""
    rc, out, err = run("-e", "print(type(io.popen), type(debug.getinfo), "
                       "type(package.loadlib), type(string.dump), "
                       "type(os.exit), type(dofile), type(sandbox.run))")
    check(rc == 0 and out == "function\t" * 6 + "function\n", "globals",
          out, err)


def t_usage():
    for args, msg in (
            (["--max-memory", "lots", "--sandbox", "x.lua"],
             "'--max-memory' needs a size such as 256M, got 'lots'"),
            (["--sandbox", "--max-seconds", "-1", "x.lua"],
             "'--max-seconds' needs a number of seconds >= 0, got '-1'"),
            (["--sandbox", "--max-instructions", "1.5", "x.lua"],
             "'--max-instructions' needs a whole number >= 0, got '1.5'"),
            (["--sandbox", "--sandbox-dir"], "'--sandbox-dir' needs an "
             "argument"),
            (["--max-memory", "1M", "x.lua"], "'--max-memory' needs --sandbox"),
            (["--sandbox-dir", ".", "x.lua"], "'--sandbox-dir' needs "
             "--sandbox"),
            (["--sandbox", "-e", "print(1)", "x.lua"], "--sandbox runs a "
             "script: -e, -l, -i and the REPL are not available in it"),
            (["--sandbox", "-i", "x.lua"], "--sandbox runs a script: -e, -l, "
             "-i and the REPL are not available in it"),
            (["--sandbox"], "--sandbox needs a script (or - for stdin)")):
        rc, out, err = run(*args)
        check(rc == 2 and err.startswith("avashear: " + msg + "\n"),
              "%s" % args, rc, err)
    rc, out, err = run("--help")
    check(rc == 0 and "--sandbox" in out and "--max-memory" in out
          and "sandbox.run" in out, "--help", out)
    rc, out, err = run("--sandbox", "--sandbox-dir", ALLOWED, "-",
                       stdin="print('from stdin', ...)\n")
    check(rc == 0 and out == "from stdin\n", "- reads stdin", rc, out, err)


# ------------------------------------------------------------------------

CASES = {name[2:]: f for name, f in sorted(globals().items())
         if name.startswith("t_") and callable(f)}


def main(argv):
    global EXE, TMP, ALLOWED, OUTSIDE, SECRET
    if argv[1:] == ["--list"]:
        print(";".join(CASES))
        return 0
    if len(argv) != 3 or (argv[2] != "--all" and argv[2] not in CASES):
        print(__doc__, file=sys.stderr)
        return 2
    EXE = os.path.abspath(argv[1])
    failed = 0
    for name in CASES if argv[2] == "--all" else [argv[2]]:
        TMP = os.path.realpath(tempfile.mkdtemp(prefix="avashear-sbx-"))
        ALLOWED = os.path.join(TMP, "allowed")
        OUTSIDE = os.path.join(TMP, "outside")
        SECRET = os.path.join(OUTSIDE, "secret.txt")
        os.makedirs(ALLOWED)
        os.makedirs(OUTSIDE)
        with open(SECRET, "w") as f:
            f.write("secret\n")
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
