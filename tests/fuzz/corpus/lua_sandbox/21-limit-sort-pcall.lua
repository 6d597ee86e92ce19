@
-- Limits: a pcall loop inside a C call (sort) catches the limit again and
-- again; where --sandbox would end the process, every instruction raises.
table.sort({ 5, 4, 3, 2, 1 }, function(a, b)
  while true do pcall(function() while true do end end) end
end)
