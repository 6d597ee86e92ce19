A
-- ava.compare and ava.csv with their options.
local q = ava.solve{ slope = s, rheology = ava.bingham{}, points = 6 }
local c = ava.compare{ p, q, labels = { "paper", "bingham" }, format = "%.3g", title = "two laws",
                       extra = { "basal_shear_rate" } }
print(c, c:column("mean_velocity")[2], c:write_csv("c.csv"))
print(ava.compare.format_table{ columjs = { { key = "a", title = "A" } }, rows = { { a = 1 }, { a = "x" }, {} } })
print(ava.csv.write("w.csv", { { z = 1, u = 2 }, { z = 3 } }, { columns = { "z", "u" }, comments = { "one", "two\nlines" }, format = "%.3f" }))
print(ava.csv.read("w.csv", { numbers = { "z" } }))
print(ava.csv.read("w.csv", { header = false }))
print(ava.csv.read(DATA, { columns = { "z", "u" }, comment = "#" }))
print(ava.csv.write_text("t.txt", "plain text\n"), ava.csv.write_texva.csv.read("missing.csv"))
