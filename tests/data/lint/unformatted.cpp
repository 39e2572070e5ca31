// SPDX-License-Identifier: MIT
// Deliberately unformatted: the lint test proves scripts/check-format catches it.
int  f( int a,int b ){ return a+b ; }
