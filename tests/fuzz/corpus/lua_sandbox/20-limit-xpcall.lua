H
-- Limits: an endless loop in an xpcall message handler.
print(xpcall(error, function(m) while true do end end, "x"))
