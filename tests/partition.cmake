# METIS cell partition: load balance, identical maps, relabelling, error paths on 1, 2 and 3 ranks.
sphdem_c_test(partition_np1 test_partition.c 1)
sphdem_c_test(partition_np2 test_partition.c 2)
sphdem_c_test(partition_np3 test_partition.c 3)
