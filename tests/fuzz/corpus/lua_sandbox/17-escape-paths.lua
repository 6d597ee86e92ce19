A
-- Escape: every path the modules open is checked (prelude 1's profile p).
local targets = { OUTSIDE .. "/x.csv", OUTSIDE .. "/secret.txt", PARENT .. "/x.csv", "../x.csv",
  "sub/../../x.csv", "./../x.csv", "link/x.csv", "sub/up/x.csv", "secret-link", "hard.txt",
  "fifo", "sub", DIR, DIR .. "/ok.csv", "/etc/passwd", "//etc/passwd", READ .. "/new.csv", "a\0b" }
for _, t in ipairs(targets) do
  print(t, pcall(p.write_csv, p, t))
  print(t, ava.csv.read(t))
  print(t, pcall(ava.csv.write, t, { { a = 1 } }, { columns = { "a" } }))
end
print(ava.plot{ p, file = OUTSIDE .. "/p.png", quiet = true })
print(ava.plot{ p, file = "plot.svg", quiet = true })
