/* test_error.c -- the error record. */
#include <criterion/criterion.h>
#include <string.h>

#include "saw/error.h"

Test(error, set_and_prefix)
{
    saw_error e;
    saw_error_clear(&e);
    cr_assert_eq(e.code, SAW_OK);
    cr_assert_eq(saw_error_set(&e, SAW_E_INVAL, "GJ_Nm2: must be > 0, got %g", -3.2e4), SAW_E_INVAL);
    saw_error_prefix(&e, "wing.ini:%d", 14);
    cr_assert_str_eq(e.msg, "wing.ini:14: GJ_Nm2: must be > 0, got -32000");
    cr_assert_str_eq(saw_error_name(SAW_E_INVAL), "SAW_E_INVAL");
}
