# auvsim tape 1
# nose down 30 deg at full speed into the bay's sand at the origin (86.4 m)
init z=83.4 theta=-30 u=1.885 rpm=1500
end 10
