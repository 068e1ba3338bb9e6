# Contact (paper eqs. 11-15, one force per patch): the sphere bounce against ANALYTIC.md at two surface
# spacings, restitution of a head-on collision, a box at rest, sticking and sliding friction, the
# history store, the patch-list reduction, walls. The driver splits the sphere pairs between ranks and
# reduces the patch sums, so 2 ranks must give the same figures.
sphdem_c_test(contact_np1 test_contact.c 1)
sphdem_c_test(contact_np2 test_contact.c 2)
