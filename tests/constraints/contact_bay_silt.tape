# auvsim tape 1
# nose down 30 deg at full speed into the bay's silt (238 m, flat)
init x=2422.3 y=618.5 z=234.97 theta=-30 u=1.885 rpm=1500
end 10
