-- avashear.csv: read and write small CSV tables, and write any text file
-- atomically (temp file in the same folder, then os.rename).
--
-- The dialect is the one the kit's data files use: one record per line,
-- comma separated, an optional header of column names, RFC 4180 double
-- quotes for fields that hold commas or quotes (no line breaks inside a
-- field), and whole-line comments starting with "#" (the place where a
-- data file states its source and its units).
--
--   local csv = require "avashear.csv"
--   local rows, info = assert(csv.read("data/vdls_table1.csv",
--                                      { numbers = { "height", "z0" } }))
--   rows[1].height, info.columns, info.comments
--   assert(csv.write("out/result.csv", rows, { columns = { "a", "b" } }))
--   assert(csv.write_text("out/note.txt", "hello\n"))
--
-- Failures that depend on the file (missing, malformed, unwritable) return
-- nil plus a message "PATH:LINE: what is wrong", as io.open does; wrong
-- arguments raise an error.

local csv = {}

local concat, insert = table.concat, table.insert
local format = string.format
local tostring, tonumber, type = tostring, tonumber, type
local io_open, os_remove, os_rename = io.open, os.remove, os.rename

---------------------------------------------------------------------------
-- Argument checks shared by the functions below.

local function check_options(fname, opts, allowed)
  if opts == nil then return {} end
  if type(opts) ~= "table" then
    error(format("%s: options must be a table, got %s", fname, type(opts)), 3)
  end
  for key, value in pairs(opts) do
    local want = allowed[key]
    if not want then
      local names = {}
      for name in pairs(allowed) do names[#names + 1] = name end
      table.sort(names)
      error(format("%s: unknown option '%s' (allowed: %s)", fname,
                   tostring(key), concat(names, ", ")), 3)
    end
    -- want: "boolean", "string", "table", "list" (of strings), or "string|false"
    local ok
    if want == "list" then
      ok = type(value) == "table"
      for i = 1, ok and #value or 0 do ok = ok and type(value[i]) == "string" end
    elseif want == "string|false" then
      ok = type(value) == "string" or value == false
    else
      ok = type(value) == want
    end
    if not ok then
      local shown = want == "list" and "a list of strings"
                    or want == "string|false" and "a string or false" or "a " .. want
      error(format("%s: option '%s' must be %s, got %s", fname, key, shown,
                   type(value) == "table" and "a table with other values" or type(value)), 3)
    end
  end
  return opts
end

local function check_path(fname, path)
  if type(path) ~= "string" or path == "" then
    error(format("%s: path must be a non-empty string, got %s", fname,
                 type(path) == "string" and "''" or type(path)), 3)
  end
end

---------------------------------------------------------------------------
-- Atomic writes.  A reader (a plot viewer, a test, another scenario) never
-- sees a half-written file: the text goes to a temp file in the target's own
-- folder (os.rename is only atomic within one file system) and is renamed
-- over the target once it is complete.

local counter = 0

local function temp_name(path)
  local dir, base = path:match("^(.*/)([^/]*)$")
  if not dir then dir, base = "", path end
  counter = counter + 1
  -- Leading dot: an interrupted run leaves a hidden file, not a lookalike.
  return format("%s.%s.%d-%d.tmp", dir, base, os.time(), counter)
end

-- Writes `text` (a string, or a function(file) that writes to an open file)
-- to `path`.  Returns true, or nil and a message; the temp file is removed
-- on every failure.
function csv.write_text(path, text)
  check_path("avashear.csv.write_text", path)
  if type(text) ~= "string" and type(text) ~= "function" then
    error("avashear.csv.write_text: text must be a string or a function, got "
          .. type(text), 2)
  end
  local tmp = temp_name(path)
  local file, err = io_open(tmp, "wb")
  if not file then return nil, err end
  local ok, werr
  if type(text) == "string" then
    ok, werr = file:write(text)
  else
    ok, werr = pcall(text, file)
  end
  local closed, cerr = file:close()
  if not ok or not closed then
    os_remove(tmp)
    if not ok and type(text) == "function" then
      error(werr, 0)   -- the caller's writer raised: pass it on, unchanged
    end
    return nil, format("%s: %s", path, tostring(werr or cerr))
  end
  local renamed, rerr = os_rename(tmp, path)
  if not renamed then
    os_remove(tmp)
    return nil, rerr
  end
  return true
end

-- The name a temp file for `path` would get (for writers that are not Lua,
-- such as gnuplot, which write there and are then renamed by the caller).
function csv.temp_name(path)
  check_path("avashear.csv.temp_name", path)
  return temp_name(path)
end

---------------------------------------------------------------------------
-- Reading.

-- Splits one line into fields.  Returns the fields, or nil and a message.
local function split_line(line)
  local fields, pos, len = {}, 1, #line
  while true do
    if line:sub(pos, pos) == '"' then
      local parts, i = {}, pos + 1
      while true do
        local q = line:find('"', i, true)
        if not q then return nil, "unterminated quoted field" end
        parts[#parts + 1] = line:sub(i, q - 1)
        if line:sub(q + 1, q + 1) == '"' then        -- "" is a literal quote
          parts[#parts + 1] = '"'
          i = q + 2
        else
          pos = q + 1
          break
        end
      end
      fields[#fields + 1] = concat(parts)
      local c = line:sub(pos, pos)
      if c == "," then
        pos = pos + 1
      elseif pos > len then
        return fields
      else
        return nil, format("unexpected '%s' after a quoted field", c)
      end
    else
      local comma = line:find(",", pos, true)
      local field = line:sub(pos, (comma or len + 1) - 1)
      if field:find('"', 1, true) then
        return nil, "quote inside an unquoted field"
      end
      fields[#fields + 1] = field:match("^%s*(.-)%s*$")
      if not comma then return fields end
      pos = comma + 1
    end
  end
end

local function as_number(text)
  -- tonumber also accepts hex and "0x..."; a data file means decimal.
  if text:match("^[%+%-]?%d*%.?%d*[eE]?[%+%-]?%d*$") and text:match("%d") then
    return tonumber(text)
  end
  local lower = text:lower()
  if lower == "nan" then return 0 / 0 end
  if lower == "inf" or lower == "+inf" then return math.huge end
  if lower == "-inf" then return -math.huge end
  return nil
end

local read_options = {
  header = "boolean",       -- first record names the columns (default true)
  columns = "list",         -- names to use when the file has no header
  numbers = "list",         -- list of columns that must hold numbers
  convert = "boolean",      -- turn fields that look like numbers into numbers (true)
  comment = "string|false", -- comment prefix (default "#"; false: none)
}

-- Reads a CSV file.  Returns rows, info: rows[i] is a table keyed by column
-- name (and rows[i].line is the record's line number in the file); info has
-- columns (names in file order), comments (comment lines without the "#")
-- and path.  Empty fields are absent (nil) from their row.  Every problem is
-- reported as nil, "PATH:LINE: message".
function csv.read(path, opts)
  check_path("avashear.csv.read", path)
  opts = check_options("avashear.csv.read", opts, read_options)
  local comment = opts.comment
  if comment == nil then comment = "#" end
  local convert = opts.convert ~= false
  local must_be_number = {}
  for _, name in ipairs(opts.numbers or {}) do must_be_number[name] = true end

  local file, err = io_open(path, "rb")
  if not file then return nil, err end
  local rows, comments, columns = {}, {}, opts.columns
  local lineno = 0
  local function fail(msg, ...)
    file:close()
    return nil, format("%s:%d: " .. msg, path, lineno, ...)
  end
  for line in file:lines() do
    lineno = lineno + 1
    line = line:gsub("\r$", "")
    if comment and line:sub(1, #comment) == comment then
      comments[#comments + 1] = line:sub(#comment + 1):gsub("^ ", "", 1)
    elseif line:match("^%s*$") then
      -- blank lines separate nothing in CSV; skip them
    else
      local fields, why = split_line(line)
      if not fields then return fail("%s", why) end
      if not columns then
        if opts.header == false then
          return fail("no header and no 'columns' option")
        end
        columns = fields
        local seen = {}
        for i, name in ipairs(columns) do
          if name == "" then return fail("column %d has an empty name", i) end
          if seen[name] then return fail("duplicate column name '%s'", name) end
          seen[name] = true
        end
        for name in pairs(must_be_number) do
          if not seen[name] then
            file:close()
            return nil, format("%s:%d: missing column '%s'", path, lineno, name)
          end
        end
      else
        if #fields ~= #columns then
          return fail("expected %d fields, got %d", #columns, #fields)
        end
        local row = { line = lineno }
        for i, name in ipairs(columns) do
          local text = fields[i]
          if text ~= "" then
            local number = as_number(text)
            if must_be_number[name] and not number then
              return fail("field '%s' is not a number: '%s'", name, text)
            end
            row[name] = (convert and number) or text
          elseif must_be_number[name] then
            return fail("field '%s' is empty, a number is required", name)
          end
        end
        rows[#rows + 1] = row
      end
    end
  end
  file:close()
  if not columns then
    return nil, format("%s:%d: no header line", path, lineno)
  end
  return rows, { columns = columns, comments = comments, path = path }
end

---------------------------------------------------------------------------
-- Writing.

local function quote(text)
  if text:find('[,"\r\n]') or text:match("^%s") or text:match("%s$")
     or text:sub(1, 1) == "#" then
    return '"' .. text:gsub('"', '""') .. '"'
  end
  return text
end

local function render(value, number_format)
  if value == nil then return "" end
  if math.type(value) == "integer" then return tostring(value) end
  if type(value) == "number" then
    if value ~= value then return "nan" end
    if value == math.huge then return "inf" end
    if value == -math.huge then return "-inf" end
    return format(number_format, value)
  end
  return quote(tostring(value))
end

local write_options = {
  columns = "list",    -- column names in order (required unless rows are arrays)
  header = "boolean",  -- header line with column names (default true)
  comments = "table",  -- lines written first, each prefixed "# " (any values, tostring'd)
  format = "string",   -- format for non-integer numbers (default "%.17g")
}

-- Writes rows (tables keyed by column name, or arrays when no columns are
-- given) to `path`, atomically.  Numbers round-trip by default ("%.17g").
-- Returns true, or nil and a message.
function csv.write(path, rows, opts)
  check_path("avashear.csv.write", path)
  if type(rows) ~= "table" then
    error("avashear.csv.write: rows must be a table, got " .. type(rows), 2)
  end
  opts = check_options("avashear.csv.write", opts, write_options)
  local columns = opts.columns
  local number_format = opts.format or "%.17g"
  local lines = {}
  for _, text in ipairs(opts.comments or {}) do
    for piece in (tostring(text) .. "\n"):gmatch("(.-)\n") do
      lines[#lines + 1] = "# " .. piece
    end
  end
  if columns and opts.header ~= false then
    local names = {}
    for i, name in ipairs(columns) do names[i] = quote(tostring(name)) end
    lines[#lines + 1] = concat(names, ",")
  end
  for i, row in ipairs(rows) do
    if type(row) ~= "table" then
      error(format("avashear.csv.write: row %d is a %s, not a table", i,
                   type(row)), 2)
    end
    local fields = {}
    if columns then
      for j, name in ipairs(columns) do
        fields[j] = render(row[name], number_format)
      end
    else
      for j = 1, #row do fields[j] = render(row[j], number_format) end
    end
    lines[#lines + 1] = concat(fields, ",")
  end
  lines[#lines + 1] = ""
  return csv.write_text(path, concat(lines, "\n"))
end

return csv
