-- Spec of avashear.csv (pure Lua, no C module): reading with line-numbered
-- errors, round trips, and atomic writes that leave no temp files.
--
--   lua5.4 spec_csv.lua REPO_ROOT WORK_DIR

local root, work = assert(arg[1], "repository root"), assert(arg[2], "work dir")
local check = dofile(root .. "/tests/scenarios/helper.lua")
check.paths(root)
local csv = require "avashear.csv"

local dir = check.fresh_dir(work, "spec_csv")
local function write(name, text)
  local path = dir .. "/" .. name
  local file = assert(io.open(path, "wb"))
  file:write(text)
  file:close()
  return path
end

check.it("reads the project's Table 1 with its comments", function()
  local rows, info = assert(csv.read(root .. "/data/vdls_table1.csv"))
  check.equal(#rows, 6, "rows")
  check.equal(info.columns[1], "avalanche", "first column")
  check.equal(#info.columns, 13, "columns")
  check.truthy(#info.comments >= 3, "comment lines")
  check.match(info.comments[1], "Table 1", "source comment")
  check.equal(rows[3].mean_velocity, 30.9, "U_m of 816 front")
  check.equal(math.type(rows[1].avalanche), "integer", "integer field")
  check.equal(rows[1].line, 8, "line number of the first record")
end)

check.it("quoted fields, empty fields, blank lines and CRLF", function()
  local path = write("quoted.csv",
    'name,note,value\r\n"a, b","say ""hi""",1.5\r\n\r\nc,,2\r\n')
  local rows = assert(csv.read(path))
  check.equal(#rows, 2, "rows")
  check.equal(rows[1].name, "a, b", "comma inside quotes")
  check.equal(rows[1].note, 'say "hi"', "doubled quote")
  check.equal(rows[1].value, 1.5, "number")
  check.equal(rows[2].note, nil, "empty field is nil")
  check.equal(rows[2].line, 4, "line counts blank lines")
end)

check.it("a row with the wrong number of fields names its line", function()
  local path = write("short.csv", "# a comment\na,b,c\n1,2,3\n4,5\n")
  local rows, err = csv.read(path)
  check.equal(rows, nil, "result")
  check.equal(err, path .. ":4: expected 3 fields, got 2", "message")
end)

check.it("a required number that is not one names line and column",
         function()
  local path = write("text.csv", "x,y\n1,2\n3,abc\n")
  local rows, err = csv.read(path, { numbers = { "y" } })
  check.equal(rows, nil, "result")
  check.equal(err, path .. ":3: field 'y' is not a number: 'abc'", "message")
  local _, err2 = csv.read(path, { numbers = { "z" } })
  check.equal(err2, path .. ":1: missing column 'z'", "missing column")
end)

check.it("malformed quotes and headers are reported with line numbers",
         function()
  local _, e1 = csv.read(write("q1.csv", 'a,b\n"open,1\n'))
  check.match(e1, ":2: unterminated quoted field$", "unterminated")
  local _, e2 = csv.read(write("q2.csv", 'a,b\n"x"y,1\n'))
  check.match(e2, ":2: unexpected 'y' after a quoted field$", "after quote")
  local _, e3 = csv.read(write("q3.csv", "a,a\n1,2\n"))
  check.match(e3, ":1: duplicate column name 'a'$", "duplicate")
  local _, e4 = csv.read(write("q4.csv", "# only a comment\n"))
  check.match(e4, ":1: no header line$", "no header")
end)

check.it("a missing file is nil plus a message", function()
  local rows, err = csv.read(dir .. "/nope.csv")
  check.equal(rows, nil, "result")
  check.match(err, "nope%.csv", "message names the file")
end)

check.it("misuse raises: bad path, unknown option", function()
  check.match(check.error_of(csv.read, 42), "path must be a non%-empty string")
  check.match(check.error_of(csv.read, "x.csv", { numbrs = {} }),
              "unknown option 'numbrs'")
  check.match(check.error_of(csv.write, dir .. "/x.csv", {}, { colums = {} }),
              "unknown option 'colums'")
end)

check.it("write then read: numbers round-trip exactly, text is quoted",
         function()
  local path = dir .. "/round.csv"
  local rows = {
    { label = "a, \"b\"", value = 0.1 + 0.2, count = 3 },
    { label = "#hash", value = 1 / 3, count = -7 },
    { label = "plain", value = 0 / 0, count = 0 },
  }
  assert(csv.write(path, rows, { columns = { "label", "value", "count" },
                                 comments = { "made by spec_csv", "two lines" } }))
  local back, info = assert(csv.read(path))
  check.equal(#info.comments, 2, "comments")
  check.equal(back[1].label, 'a, "b"', "quoted text")
  check.equal(back[1].value, 0.1 + 0.2, "exact double")
  check.equal(back[2].label, "#hash", "leading # is quoted, not a comment")
  check.equal(back[2].value, 1 / 3, "exact double")
  check.equal(back[2].count, -7, "integer")
  check.truthy(back[3].value ~= back[3].value, "NaN round trip")
  check.no_temp_files(dir)
end)

check.it("write_text replaces a file atomically and leaves no temp file",
         function()
  local path = dir .. "/note.txt"
  assert(csv.write_text(path, "old\n"))
  assert(csv.write_text(path, "new\n"))
  check.equal(check.read_file(path), "new\n", "content")
  assert(csv.write_text(path, function(file) file:write("from ", "writer\n") end))
  check.equal(check.read_file(path), "from writer\n", "writer function")
  check.no_temp_files(dir)
end)

check.it("a failing writer keeps the old file and removes the temp file",
         function()
  local path = dir .. "/keep.txt"
  assert(csv.write_text(path, "kept\n"))
  local err = check.error_of(csv.write_text, path, function(file)
    file:write("half")
    error("writer broke", 0)
  end)
  check.equal(err, "writer broke", "error passed on")
  check.equal(check.read_file(path), "kept\n", "old content")
  check.no_temp_files(dir)
end)

check.it("writing into a missing folder fails cleanly", function()
  local ok, err = csv.write_text(dir .. "/no/such/folder/x.txt", "x")
  check.equal(ok, nil, "result")
  check.match(err, "No such file", "message")
  check.no_temp_files(dir)
end)

os.exit(check.finish())
