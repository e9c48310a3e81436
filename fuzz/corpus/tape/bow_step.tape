# auvsim tape 1
# both bow planes step 10 deg (nose up) at 5 s
init u=1.5 z=20 rpm=1193.662
5.0 bow=10
end 50.0
