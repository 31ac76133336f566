#include "server/auth.h"

#include <gtest/gtest.h>

#include <fstream>

#include "server/ids.h"
#include "server/tenants.h"
#include "test_server.h"

namespace modalfold::server {
namespace {

TEST(Auth, ConstantTimeEqual) {
  EXPECT_TRUE(constant_time_equal("secret", "secret"));
  EXPECT_FALSE(constant_time_equal("secret", "secreT"));
  EXPECT_FALSE(constant_time_equal("secret", "secret2"));
  EXPECT_FALSE(constant_time_equal("", "x"));
  EXPECT_TRUE(constant_time_equal("", ""));
}

TEST(Auth, TokenFile) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "token") << "  s3cr3t\n";
  auto auth = TokenAuthenticator::from_file((dir.path() / "token").string());
  ASSERT_TRUE(auth.ok());
  EXPECT_TRUE(auth->enabled());
  std::ofstream(dir.path() / "empty") << "\n";
  EXPECT_EQ(TokenAuthenticator::from_file((dir.path() / "empty").string()).status().code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(TokenAuthenticator::from_file((dir.path() / "none").string()).status().code(),
            StatusCode::kNotFound);
  EXPECT_FALSE(TokenAuthenticator().enabled());
}

TEST(Auth, TenantsFile) {
  auto parsed = parse_tenant_tokens("# tenants\n\nalice  a-token\n  bob\tb-token  \n", "t", {});
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  ASSERT_EQ(parsed->size(), 2u);
  const TokenAuthenticator auth(*parsed);
  ASSERT_NE(auth.tenant_of("Bearer a-token"), nullptr);
  EXPECT_EQ(*auth.tenant_of("Bearer a-token"), "alice");
  EXPECT_EQ(*auth.tenant_of("Bearer b-token"), "bob");
  EXPECT_EQ(auth.tenant_of("Bearer a-tokem"), nullptr);
  EXPECT_EQ(auth.tenant_of("a-token"), nullptr);
  EXPECT_EQ(auth.tenant_of("Bearer "), nullptr);
  // --auth-token-file's token is the default tenant, next to the file's tenants.
  auto both = parse_tenant_tokens("alice a\n", "t", {{kDefaultTenant, "d"}});
  ASSERT_TRUE(both.ok());
  EXPECT_EQ(*TokenAuthenticator(*both).tenant_of("Bearer d"), kDefaultTenant);
  // Quotas of a tenant's own, after its token; the ones it does not set stay unset.
  auto own = parse_tenant_tokens(
      "alice a sessions=2 memory-share=512M\nbob b computations=0 memory-share=0.25 "
      "queued-jobs=7\n",
      "t", {});
  ASSERT_TRUE(own.ok()) << own.status().message();
  const TenantQuotaOverrides& alice = (*own)[0].quotas;
  EXPECT_EQ(alice.sessions, 2);
  EXPECT_FALSE(alice.queued_jobs || alice.computations);
  ASSERT_TRUE(alice.memory_share);
  EXPECT_EQ(alice.memory_share->of(std::int64_t{1} << 40), std::int64_t{512} << 20);
  const TenantQuotaOverrides& bob = (*own)[1].quotas;
  EXPECT_EQ(bob.computations, 0);
  EXPECT_EQ(bob.queued_jobs, 7);
  EXPECT_FALSE(bob.sessions);
  ASSERT_TRUE(bob.memory_share);
  EXPECT_EQ(bob.memory_share->of(std::int64_t{4} << 30), std::int64_t{1} << 30);
  EXPECT_EQ(own_caps(*own, &TenantQuotaOverrides::sessions),
            (std::map<std::string, int>{{"alice", 2}}));

  const std::pair<const char*, const char*> bad[] = {
      {"alice\n", "'t' line 1: expected \"tenant-name token [sessions=N]"},
      {"alice a b\n", "line 1: unknown field \"b\"; expected \"tenant-name token ["},
      {"al ice a\n", "line 1: unknown field \"a\""},
      {"al\x1b[2Jice a\n", "line 1: tenant name \"al\\x1b[2Jice\" must be"},
      {"alice a\nalice b\n", "line 2: tenant \"alice\" is given twice"},
      {"alice a\nbob a\n", "line 2: tenant \"bob\" has the token of \"alice\""},
      {"# nobody\n", "names no tenant"},
  };
  for (const auto& [text, message] : bad) {
    auto result = parse_tenant_tokens(text, "t", {});
    ASSERT_FALSE(result.ok()) << text;
    EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(result.status().message().find(message), std::string::npos)
        << result.status().message();
  }
  EXPECT_TRUE(is_valid_tenant_name("team-a.prod_1"));
  EXPECT_FALSE(is_valid_tenant_name(std::string(65, 'a')));
  EXPECT_FALSE(is_valid_tenant_name(""));
}

}  // namespace
}  // namespace modalfold::server
