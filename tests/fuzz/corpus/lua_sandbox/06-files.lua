F
-- Prelude 6: files inside DIR (allowed), READ (read only) and escapes.
print(p:write_csv("out/a.csv"), os.execute("mkdir -p 'out/b'"), p:write_csv("out/b/a.csv"))
print(ava.csv.read("p.csv"), ava.csv.read(DATA))
print(ava.csv.write("rows.csv", { { z = 1, u = 2 } }, { columns = { "z", "u" } }))
print(ava.plot{ p, file = "p.png", quiet = true })
print(p:write_csv(READ .. "/x.csv"), p:write_csv(DATA))
print(p:write_csv(OUTSIDE .. "/x.csv"), p:write_csv(PARENT .. "/x.csv"))
print(p:write_csv("../x.csv"), p:write_csv("sub/../../x.csv"), p:write_csv("link/x.csv"))
print(p:write_csv("sub/up/x.csv"), p:write_csv("secret-link"), p:write_csv("hard.txt"))
print(ava.csv.read("fifo"), ava.csv.read("hard.txt"), ava.csv.read(OUTSIDE .. "/secret.txt"))
print(ava.csv.read("/etc/passwd"), p:write_csv("a\0b.csv"), pcall(p.write_csv, p, ""), p:write_csv(DIR))
